"""Closed, outward-oriented shells of a house: the building and each room.

What city and building models (CityJSON LoD2, IFC) are made of, from the
faces :mod:`housewire_data.views.mesh` finds:

* the **building**: the exterior prism's floor (``ground``) and wall quads
  (``wall``), the roof's faces seen from above (``roof``), the roof's vertical
  faces (``gable``: a gable end, which the mesh finds in its vertical plane,
  as seen from above it has no area), and the underside of the overhang
  (``overhang``: the eave polygon with the exterior's ceiling outline as its
  hole, facing down). Together they
  bound the union of the exterior prism and the roof's volume.
* each **room**: its prism's ``floor``, ``ceiling`` and ``wall`` faces.

Coincident vertices are welded (1e-9), every edge of a closed shell is
checked to bound exactly two faces, and the faces are oriented consistently
across their edges and then outwards (positive signed volume). A shell that
does not close is returned open (``closed=False``) with the reason, as the
mesh reports open faces: nothing is invented.
"""

from __future__ import annotations

from collections import defaultdict, deque
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import MultiLineString, Polygon
from shapely.geometry.polygon import orient

from housewire_data.format.house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, SEMANTIC_ROOM, House

from .mesh import house_mesh

__all__ = ["Shell", "HouseSolids", "house_solids", "signed_volume", "surface_normal"]

_WELD = 1e-9
_TOL = 1e-9

Ring = tuple[int, ...]


@dataclass
class Shell:
    """Planar surfaces bounding one volume.

    Attributes
    ----------
    surfaces : list of list of tuple of int
        Per surface, its rings as welded vertex indices: the outer ring first,
        then its holes (only ``overhang`` has one). Outward-oriented where
        ``closed`` (counter-clockwise seen from outside; holes the other way).
    kinds : list of str
        Per surface: ``ground``, ``wall``, ``gable``, ``roof``, ``overhang``
        (building) or ``floor``, ``ceiling``, ``wall`` (room).
    closed : bool
        Every edge bounds exactly two surfaces, and they are oriented.
    """

    surfaces: list[list[Ring]] = field(default_factory=list)
    kinds: list[str] = field(default_factory=list)
    closed: bool = False


@dataclass
class HouseSolids:
    """The shells of one house, on one welded vertex array.

    Attributes
    ----------
    vertices : (W, 3) float64
        The house's vertices (its own normalized coordinates), coincident ones welded.
    building : Shell
    rooms : list of (int, Shell)
        The component index of each room and its shell, in component order.
    problems : list of str
        What could not be closed, one line each.
    """

    vertices: np.ndarray
    building: Shell
    rooms: list[tuple[int, Shell]]
    problems: list[str]

    def summary(self) -> str | None:
        """One line naming the shells that do not close and the first cause, or ``None``."""
        open_rooms = sum(not s.closed for _, s in self.rooms)
        parts = (["building"] if not self.building.closed else []) + (
            [f"{open_rooms} of {len(self.rooms)} rooms"] if open_rooms else [])
        if not parts:
            return None
        return "not closed: " + " and ".join(parts) + (f" (first: {self.problems[0]})" if self.problems else "")


def signed_volume(vertices: np.ndarray, surfaces: list[list[Ring]]) -> float:
    """The volume a closed surface encloses, positive when it is oriented outwards.

    Divergence theorem on a fan of every ring (holes oriented against their
    outer ring cancel their share): ``sum p0 . (pi x pi+1) / 6``.

    Parameters
    ----------
    vertices : (W, 3) float
    surfaces : list of list of tuple of int
    """
    first: list[int] = []
    second: list[int] = []
    third: list[int] = []
    for rings in surfaces:
        for r in rings:
            first += [r[0]] * (len(r) - 2)
            second += r[1:-1]
            third += r[2:]
    if not first:
        return 0.0
    p = vertices - vertices.mean(axis=0)  # about the centroid: smaller products, less rounding
    return float(np.einsum("ij,ij->i", p[first], np.cross(p[second], p[third])).sum()) / 6.0


def surface_normal(vertices: np.ndarray, rings: list[Ring]) -> np.ndarray:
    """The area vector of a planar surface (Newell's method over its rings): (3,) float64,
    its length the area, its direction the side its outer ring turns counter-clockwise about."""
    n = np.zeros(3)
    for r in rings:
        p = vertices[list(r)]
        q = np.roll(p, -1, axis=0)
        n += 0.5 * np.cross(p, q).sum(axis=0)
    return n


def _weld(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    key = np.round(vertices / _WELD).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # welded vertices in order of first appearance: stable numbering
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return vertices[first[order]], rank[inverse.reshape(-1)]


def _ring(ids, weld: np.ndarray) -> Ring | None:
    r = [int(weld[i]) for i in ids]
    r = [v for k, v in enumerate(r) if v != r[k - 1]]
    return tuple(r) if len(r) >= 3 else None


def _edges(rings: list[Ring]):
    for r in rings:
        for k in range(len(r)):
            yield r[k], r[(k + 1) % len(r)]


def _close_and_orient(vertices: np.ndarray, shell: Shell, name: str, problems: list[str]) -> None:
    """Check that every edge bounds two surfaces, orient them consistently, then outwards."""
    uses: dict[tuple[int, int], list[tuple[int, int]]] = defaultdict(list)
    for si, rings in enumerate(shell.surfaces):
        for a, b in _edges(rings):
            uses[(min(a, b), max(a, b))].append((si, 1 if a < b else -1))
    bad = [e for e, u in uses.items() if len(u) != 2]
    if not shell.surfaces or bad:
        problems.append(f"{name}: not closed ({len(bad)} of {len(uses)} edges bound other than two surfaces)")
        return
    flip = [0] * len(shell.surfaces)  # 0 unvisited, 1 keep, -1 reverse
    neighbours: dict[int, list[tuple[int, int, int]]] = defaultdict(list)
    for (s1, d1), (s2, d2) in uses.values():
        neighbours[s1].append((s2, d1, d2))
        neighbours[s2].append((s1, d2, d1))
    for start in range(len(shell.surfaces)):
        if flip[start]:
            continue
        if start:
            problems.append(f"{name}: not closed (its surfaces fall into more than one piece)")
            return
        flip[start] = 1
        todo = deque([start])
        while todo:
            s = todo.popleft()
            for t, ds, dt in neighbours[s]:
                want = -flip[s] * ds * dt  # the neighbour runs the shared edge the other way
                if not flip[t]:
                    flip[t] = want
                    todo.append(t)
                elif flip[t] != want:
                    problems.append(f"{name}: not orientable (a surface meets its neighbours both ways)")
                    return
    surfaces = [rings if f == 1 else [r[::-1] for r in rings] for rings, f in zip(shell.surfaces, flip)]
    if signed_volume(vertices, surfaces) < 0:
        surfaces = [[r[::-1] for r in rings] for rings in surfaces]
    shell.surfaces = surfaces
    shell.closed = True


def _eave(house: House, roof: int, weld: np.ndarray) -> tuple[list[Polygon], list[Ring], float | None]:
    """The roof's lowest horizontal outline: polygons seen from above and their rings (welded ids)."""
    v = house.vertices
    l = house.lines[house.component == roof]
    z0 = float(v[np.unique(l), 2].min())
    flat = l[(np.abs(v[l[:, 0], 2] - z0) < _TOL) & (np.abs(v[l[:, 1], 2] - z0) < _TOL)]
    if not len(flat):
        return [], [], None
    lookup = {(round(v[i, 0], 9), round(v[i, 1], 9)): i for i in np.unique(flat).tolist()}
    polys, rings = [], []
    for p in shapely.polygonize(MultiLineString(v[flat][:, :, :2].tolist()).geoms).geoms:
        if p.area <= _TOL:
            continue
        p = orient(p, 1.0)
        ids = [lookup.get((round(x, 9), round(y, 9))) for x, y in list(p.exterior.coords)[:-1]]
        r = None if None in ids else _ring(ids, weld)
        if r is not None:
            polys.append(p)
            rings.append(r)
    return polys, rings, z0


def house_solids(house: House) -> HouseSolids:
    """The building's shell and every room's shell (see the module docstring).

    Parameters
    ----------
    house : House

    Returns
    -------
    HouseSolids
    """
    vertices, weld = _weld(house.vertices)
    mesh = house_mesh(house)
    problems = list(mesh.open_faces)
    sem = np.full(house.n_components, -1)
    sem[house.component] = house.semantic
    exterior = np.flatnonzero(sem == SEMANTIC_EXTERIOR)
    roofs = np.flatnonzero(sem == SEMANTIC_ROOF)

    building = Shell()

    def add(shell: Shell, rings, kind: str) -> None:
        rs = [r for r in rings if r is not None]
        if rs:
            shell.surfaces.append(rs)
            shell.kinds.append(kind)

    if len(exterior) == 1 and len(roofs) == 1:
        ext, roof = int(exterior[0]), int(roofs[0])
        ceilings = []
        for f in mesh.by_component(ext):
            if f.kind == "ceiling":
                ceilings.append(f)
            else:
                add(building, [_ring(f.vertices, weld)], "ground" if f.kind == "floor" else "wall")
        for f in mesh.by_component(roof):  # its sloped faces and its vertical ones (a gable end)
            add(building, [_ring(f.vertices, weld)], f.kind)
        eaves, eave_rings, z0 = _eave(house, roof, weld)
        ceiling_z = [float(house.vertices[f.vertices[0], 2]) for f in ceilings]
        if z0 is None or not ceilings:
            problems.append("building: no eave outline or no exterior ceiling to join the roof to the walls")
        elif any(abs(z - z0) > 1e-7 for z in ceiling_z):
            problems.append(f"building: the eave (z {z0:.6g}) is not at the exterior's ceiling height "
                            f"(z {ceiling_z[0]:.6g})")
        else:
            holes = [(Polygon(vertices[list(r), :2]), r) for r in (_ring(f.vertices, weld) for f in ceilings) if r]
            for poly, outer in zip(eaves, eave_rings):
                inner = []
                for hp, r in holes:
                    if poly.contains(hp.representative_point()):
                        # a hole runs clockwise seen from above when its outer ring runs counter-clockwise
                        inner.append(r if Polygon(vertices[list(r), :2]).exterior.is_ccw is False else r[::-1])
                if sum(Polygon(vertices[list(r), :2]).area for r in inner) < poly.area - _TOL:
                    add(building, [outer, *inner], "overhang")
                # else: no overhang, the eave is the ceiling outline and the welded edges meet
        _close_and_orient(vertices, building, "building", problems)
    else:
        problems.append(f"building: {len(exterior)} exterior and {len(roofs)} roof components (one of each expected)")

    rooms = []
    for c in np.flatnonzero(sem == SEMANTIC_ROOM).tolist():
        shell = Shell()
        for f in mesh.by_component(c):
            add(shell, [_ring(f.vertices, weld)], f.kind)
        _close_and_orient(vertices, shell, f"room {c}", problems)
        rooms.append((c, shell))
    return HouseSolids(vertices=vertices, building=building, rooms=rooms, problems=problems)
