"""Wireframe to mesh: the faces a house's segments bound.

* A prism (walls or a room): its floor and ceiling are the polygons the
  horizontal segments at its two heights enclose (shapely's polygonize), and
  each floor edge whose two verticals and ceiling edge exist bounds a wall quad.
* The roof: a height field over the eave, so its faces are the polygons its
  segments enclose seen from above, lifted back to their vertices' heights;
  every face is checked to be planar. Its vertical faces (a gable end: seen
  from above, a line) are the polygons that the edges those faces leave open
  enclose in their vertical planes (kind ``gable``).

Nothing is invented: a face whose bounding segments are missing is reported
as open and left out, and the rest is still returned.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiLineString, Polygon

from housewire_data.format.house import SEMANTIC_ROOF, House

__all__ = ["Face", "HouseMesh", "component_faces", "house_mesh", "triangulate_faces"]

_TOL = 1e-9


@dataclass(frozen=True)
class Face:
    """A planar polygon face: vertex indices of the house, in order."""

    vertices: tuple[int, ...]
    component: int
    kind: str  # floor | ceiling | wall | roof | gable (a roof's vertical face)


@dataclass
class HouseMesh:
    faces: list[Face] = field(default_factory=list)
    open_faces: list[str] = field(default_factory=list)  # what could not be closed, per component

    def by_component(self, c: int) -> list[Face]:
        return [f for f in self.faces if f.component == c]


def _xy_index(vertices: np.ndarray, idx: np.ndarray) -> dict[tuple[float, float], list[int]]:
    out: dict[tuple[float, float], list[int]] = {}
    for i in idx.tolist():
        out.setdefault((round(vertices[i, 0], 9), round(vertices[i, 1], 9)), []).append(i)
    return out


def _polygons(vertices: np.ndarray, lines: np.ndarray) -> list[Polygon]:
    if len(lines) == 0:
        return []
    segs = vertices[lines][:, :, :2]
    # noded first: seen from above, a gable end's sloped edges lie along its eave edge (a T where the
    # ridge end stands over the eave's middle), and polygonize closes no ring through an unsplit segment
    noded = shapely.unary_union(MultiLineString(segs.tolist()))
    return [p for p in shapely.polygonize(shapely.get_parts(noded)).geoms if p.area > _TOL]


def _ring_ids(poly: Polygon, lookup: dict, pick) -> tuple[int, ...] | None:
    ids = []
    for x, y in list(poly.exterior.coords)[:-1]:
        cands = lookup.get((round(x, 9), round(y, 9)))
        if not cands:
            return None
        ids.append(pick(cands))
    return tuple(ids)


def _planar(vertices: np.ndarray, ids: tuple[int, ...], tol: float = 1e-7) -> bool:
    p = vertices[list(ids)]
    c = p.mean(axis=0)
    s = np.linalg.svd(p - c, compute_uv=False)
    return bool(s[-1] <= tol * max(1.0, s[0]))


def _vertical_faces(vertices: np.ndarray, open_edges: list[tuple[int, int]]) -> list[tuple[int, ...]]:
    """Faces in vertical planes that the open edges bound (a gable end: seen from above it is a line).

    The edges are grouped by the vertical plane through them (an edge that is
    itself vertical joins every plane it lies in), and each group is polygonized
    in its plane's (along, up) coordinates.
    """
    planes: dict[tuple[float, float, float], list[tuple[int, int]]] = defaultdict(list)
    upright = []
    for a, b in open_edges:
        d = vertices[b, :2] - vertices[a, :2]
        n = float(np.hypot(*d))
        if n < _TOL:
            upright.append((a, b))
            continue
        d = d / n
        if d[0] < -_TOL or (abs(d[0]) <= _TOL and d[1] < 0):
            d = -d
        off = float(d[0] * vertices[a, 1] - d[1] * vertices[a, 0])
        planes[(round(d[0], 7), round(d[1], 7), round(off, 7))].append((a, b))
    faces = []
    for (dx, dy, off), edges in planes.items():
        d = np.array([dx, dy])
        for a, b in upright:
            if abs(d[0] * vertices[a, 1] - d[1] * vertices[a, 0] - off) < 1e-7:
                edges = edges + [(a, b)]
        ids = sorted({i for e in edges for i in e})
        st = {i: (float(vertices[i, :2] @ d), float(vertices[i, 2])) for i in ids}
        lookup = {(round(s, 9), round(z, 9)): i for i, (s, z) in st.items()}
        noded = shapely.unary_union(MultiLineString([[st[a], st[b]] for a, b in edges]))
        for p in shapely.polygonize(shapely.get_parts(noded)).geoms:
            if p.area <= _TOL:
                continue
            ring = [lookup.get((round(s, 9), round(z, 9))) for s, z in list(p.exterior.coords)[:-1]]
            if None not in ring:
                faces.append(tuple(ring))
    return faces


def component_faces(house: House, c: int) -> tuple[list[Face], list[str]]:
    """Faces of one component, and what could not be closed."""
    v = house.vertices
    l = house.lines[house.component == c]
    idx = np.unique(l)
    z = v[idx, 2]
    faces: list[Face] = []
    problems: list[str] = []
    d = v[l[:, 1]] - v[l[:, 0]]
    horizontal = np.abs(d[:, 2]) < 1e-9
    vertical = np.linalg.norm(d[:, :2], axis=1) < 1e-9
    is_roof = house.semantic[house.component == c][0] == SEMANTIC_ROOF
    if not is_roof:
        lo, hi = z.min(), z.max()
        for level, kind in ((lo, "floor"), (hi, "ceiling")):
            sel = horizontal & (np.abs(v[l[:, 0], 2] - level) < 1e-9)
            at = idx[np.abs(z - level) < 1e-9]
            lookup = _xy_index(v, at)
            polys = _polygons(v, l[sel])
            if not polys:
                problems.append(f"component {c}: {kind} is open (its outline has a gap)")
            for p in polys:
                ids = _ring_ids(p, lookup, lambda cands: cands[0])
                if ids is not None:
                    faces.append(Face(ids, c, kind))
        edges = {tuple(e) for e in np.sort(l, axis=1).tolist()}
        up: dict[int, int] = {}
        for a, b in l[vertical].tolist():
            lo_v, hi_v = (a, b) if v[a, 2] < v[b, 2] else (b, a)
            up[lo_v] = hi_v
        missing = 0
        for a, b in l[horizontal & (np.abs(v[l[:, 0], 2] - lo) < 1e-9)].tolist():
            ta, tb = up.get(a), up.get(b)
            if ta is not None and tb is not None and (min(ta, tb), max(ta, tb)) in edges:
                faces.append(Face((a, b, tb, ta), c, "wall"))
            else:
                missing += 1
        # a ceiling edge above a missing floor edge: that wall is open too
        down = {t: b for b, t in up.items()}
        for ta, tb in l[horizontal & (np.abs(v[l[:, 0], 2] - hi) < 1e-9)].tolist():
            a, b = down.get(ta), down.get(tb)
            if a is not None and b is not None and (min(a, b), max(a, b)) not in edges:
                missing += 1
        if missing:
            problems.append(f"component {c}: {missing} wall quads open (a vertical or ceiling edge is missing)")
    else:
        sel = ~vertical
        lookup = _xy_index(v, idx)
        polys = _polygons(v, l[sel])
        if not polys:
            problems.append(f"component {c}: no closed roof face")
        for p in polys:
            ids = _roof_ring(p, lookup, v)
            if ids is None:
                problems.append(f"component {c}: a roof cycle has a corner at no roof vertex")
            elif _planar(v, ids):
                faces.append(Face(ids, c, "roof"))
            else:
                problems.append(f"component {c}: a roof cycle of {len(ids)} segments is not planar")
        # a gable end is vertical, so seen from above it is a line: the roof's edges that the faces above leave
        # open (its rafters, and the eave edge under it that no sloped face holds) bound it in their vertical plane
        uses: dict[tuple[int, int], int] = defaultdict(int)
        for f in faces:
            for a, b in zip(f.vertices, f.vertices[1:] + f.vertices[:1]):
                uses[(min(a, b), max(a, b))] += 1
        open_edges = [(a, b) for a, b in l.tolist() if uses[(min(a, b), max(a, b))] < 2]
        for ring in _vertical_faces(v, open_edges):
            faces.append(Face(ring, c, "gable"))
    return faces, problems


def _roof_ring(poly: Polygon, lookup: dict, v: np.ndarray, limit: int = 4096) -> tuple[int, ...] | None:
    """The roof vertices of a cycle seen from above, in its order.

    A gable end is vertical, so seen from above its edges lie along its eave edge: two vertices can
    share a corner's ``(x, y)`` (a vertical roof edge), and a higher edge can pass over a lower
    vertex (the noded outline then has a corner there, on a straight line, that is no corner of the
    face). The first planar choice is taken, higher vertices first and such a straight-line corner
    kept before it is dropped; where none is planar, the highest of each (the caller reports it).
    """
    xy = np.asarray(poly.exterior.coords)[:-1]
    cands: list[list[int | None]] = []
    for k, (x, y) in enumerate(xy):
        at = lookup.get((round(x, 9), round(y, 9)))
        if not at:
            return None
        a, b = xy[k - 1] - xy[k], xy[(k + 1) % len(xy)] - xy[k]
        straight = abs(a[0] * b[1] - a[1] * b[0]) <= 1e-9 * np.linalg.norm(a) * np.linalg.norm(b)
        cands.append(sorted(at, key=lambda i: -v[i, 2]) + ([None] if straight else []))
    highest = tuple(c[0] for c in cands if c[0] is not None)
    if all(len(c) == 1 for c in cands) or np.prod([len(c) for c in cands]) > limit:
        return highest
    for choice in itertools.product(*cands):
        ids = tuple(i for i in choice if i is not None)
        if len(ids) >= 3 and _planar(v, ids):
            return ids
    return highest


def house_mesh(house: House) -> HouseMesh:
    """Every face of every component (see the module docstring)."""
    out = HouseMesh()
    for c in range(house.n_components):
        if not np.any(house.component == c):
            continue
        f, p = component_faces(house, c)
        out.faces += f
        out.open_faces += p
    return out


def triangulate_faces(vertices: np.ndarray, faces: list[Face]) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of planar polygon faces (constrained Delaunay in the face's plane),
    on the house's own vertices.

    Returns
    -------
    triangles : (T, 3) int64
    face_of : (T,) int64
        The face each triangle belongs to.
    """
    tris, owner = [], []
    for fi, f in enumerate(faces):
        ids = list(f.vertices)
        if len(ids) == 3:
            tris.append(ids)
            owner.append(fi)
            continue
        p = vertices[ids]
        c = p.mean(axis=0)
        _, _, vt = np.linalg.svd(p - c)
        uv = (p - c) @ vt[:2].T
        poly = Polygon(uv)
        if not poly.is_valid:
            continue
        lookup = {(round(a, 9), round(b, 9)): i for (a, b), i in zip(uv.tolist(), ids)}
        for t in shapely.constrained_delaunay_triangles(poly).geoms:
            corner = [lookup.get((round(a, 9), round(b, 9))) for a, b in list(t.exterior.coords)[:-1]]
            if None in corner:
                continue
            tris.append(corner)
            owner.append(fi)
    return np.array(tris, dtype=np.int64).reshape(-1, 3), np.array(owner, dtype=np.int64)
