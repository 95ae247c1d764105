"""Roofs by CGAL's straight skeleton (through ``compas_cgal``).

The eave is the exterior outline offset outward by the overhang (mitred, with
shapely), at the ceiling height. Its straight skeleton, extruded by CGAL with
per-edge angles, is the roof:

* ``hip``: every edge at the published slope 0.5 (atan 0.5 = 26.565 degrees);
* ``gable``: the edges parallel to the shorter side of the eave's bounding box
  rise vertically (90 degrees) as gable ends, the others slope; capped at the
  hip roof's ridge height;
* ``mansard``: the hip roof cut flat at a maximum height (default: 60 % of
  the hip ridge height).

The roof segments are the edges between non-coplanar faces of CGAL's mesh.
Nothing here constructs roof geometry by hand.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from housewire_data.format.errors import GeometryError
from housewire_data.format.house import ROOF_STYLES

__all__ = ["ROOF_STYLES", "ROOF_CHOICES", "HIP_SLOPE", "eave_polygon", "skeleton_roof", "roof_wireframe"]

#: What ``hwire build-dataset --roof`` takes: a style, or ``mixed`` (one drawn per plan).
ROOF_CHOICES = (*ROOF_STYLES, "mixed")
HIP_SLOPE = 0.5
_HIP_ANGLE = math.degrees(math.atan(HIP_SLOPE))
_MANSARD_FRACTION = 0.6


def eave_polygon(outline_xy: np.ndarray, overhang: float) -> np.ndarray:
    """The outline offset outward by ``overhang`` with mitred corners.

    Notches narrower than twice the overhang close, so the eave can have fewer
    corners than the walls.

    Parameters
    ----------
    outline_xy : (K, 2) float
        ``(x, y)`` of the exterior outline.
    overhang : float

    Returns
    -------
    (M, 2) float64
        Counter-clockwise ``(x, y)`` corners (in a y-up frame), no repeated or
        collinear points.
    """
    poly = Polygon(outline_xy)
    if not poly.is_valid or poly.area <= 0:
        raise GeometryError(f"invalid exterior outline ({shapely.is_valid_reason(poly)})")
    grown = poly.buffer(overhang, join_style="mitre", mitre_limit=10.0) if overhang > 0 else poly
    if grown.geom_type != "Polygon":
        raise GeometryError("the eave polygon is not a single polygon")
    grown = shapely.geometry.polygon.orient(grown.simplify(0.0), sign=1.0)
    return np.asarray(grown.exterior.coords, dtype=np.float64)[:-1]


def _gable_angles(eave: np.ndarray) -> list[float]:
    lo, hi = eave.min(axis=0), eave.max(axis=0)
    short_axis = int(np.argmin(hi - lo))  # 0: x extent is shorter
    angles = []
    n = len(eave)
    for i in range(n):
        # CGAL's contour edges start with the edge from the last point to the first
        p, q = eave[i - 1], eave[i]
        d = np.abs(q - p)
        along_short = d[short_axis] > d[1 - short_axis]
        angles.append(90.0 if along_short else _HIP_ANGLE)
    return angles


def skeleton_roof(eave: np.ndarray, style: str = "hip", max_height: float | None = None) -> tuple[np.ndarray, list[list[int]]]:
    """CGAL's skeleton extrusion of the eave polygon.

    Parameters
    ----------
    eave : (M, 2) float
        Counter-clockwise corners.
    style : {"hip", "gable", "mansard"}
    max_height : float, optional
        Cap for ``gable`` and ``mansard`` (default: the hip ridge height, or
        60 % of it for ``mansard``).

    Returns
    -------
    vertices : (P, 3) float64
        Heights from 0 at the eave.
    faces : list of list of int
        Planar polygon faces; the eave face (all heights 0) included.
    """
    from compas_cgal import _straight_skeleton_2 as cgal_skeleton

    if style not in ROOF_STYLES:
        raise GeometryError(f"unknown roof style {style!r} (known: {', '.join(ROOF_STYLES)})")
    V = np.ascontiguousarray(np.column_stack([eave, np.zeros(len(eave))]), dtype=np.float64)

    def extrude(angles: list[float], height: float) -> tuple[np.ndarray, list[list[int]]]:
        # the compiled call behind compas_cgal.straight_skeleton_2.extrude, without the
        # Python mesh object and triangulation it builds for display (about 4 ms a roof)
        try:
            verts, faces = cgal_skeleton.extrude_straight_skeleton(V, [], [angles], True, float(height))
        except RuntimeError as e:
            raise GeometryError(f"CGAL could not extrude the {style} roof ({e})") from None
        return np.asarray(verts, dtype=np.float64), [list(map(int, f)) for f in faces]

    hip = extrude([_HIP_ANGLE] * len(eave), -1.0)
    if style == "hip":
        return hip
    ridge = float(hip[0][:, 2].max())
    if style == "mansard":
        return extrude([_HIP_ANGLE] * len(eave), max_height if max_height is not None else _MANSARD_FRACTION * ridge)
    return extrude(_gable_angles(eave), max_height if max_height is not None else ridge)


def roof_wireframe(vertices: np.ndarray, faces: list[list[int]], tol: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """The roof lines of a skeleton mesh: every face edge except those between coplanar faces.

    Coincident vertices are merged first and vertices no line uses are dropped.

    Parameters
    ----------
    vertices : (P, 3) float
    faces : list of list of int

    Returns
    -------
    vertices : (Q, 3) float64
    lines : (R, 2) int64
    """
    # merge coincident vertices (CGAL can emit one node per coinciding event)
    key = np.round(vertices / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1).tolist()
    verts = vertices[first]
    vl = verts.tolist()  # faces are small: plain Python beats numpy calls per face
    planes: list = []
    edge_faces: dict[tuple[int, int], list[int]] = {}
    for fi, f in enumerate(faces):
        f = [inverse[i] for i in f]
        f = [v for k, v in enumerate(f) if v != f[k - 1]]
        if len(f) < 3:
            planes.append(None)
            continue
        # Newell's method, robust for non-convex faces
        nx = ny = nz = cx = cy = cz = 0.0
        for k in range(len(f)):
            p, q = vl[f[k]], vl[f[(k + 1) % len(f)]]
            nx += (p[1] - q[1]) * (p[2] + q[2])
            ny += (p[2] - q[2]) * (p[0] + q[0])
            nz += (p[0] - q[0]) * (p[1] + q[1])
            cx, cy, cz = cx + p[0], cy + p[1], cz + p[2]
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        if norm == 0:
            planes.append(None)
            continue
        nx, ny, nz = nx / norm, ny / norm, nz / norm
        planes.append((nx, ny, nz, (nx * cx + ny * cy + nz * cz) / len(f)))
        for k in range(len(f)):
            a, b = f[k - 1], f[k]
            edge_faces.setdefault((a, b) if a < b else (b, a), []).append(fi)
    lines = []
    for e, fs in edge_faces.items():
        if len(fs) == 2 and planes[fs[0]] is not None and planes[fs[1]] is not None:
            a, b = planes[fs[0]], planes[fs[1]]
            dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
            if abs(abs(dot) - 1) < 1e-9 and abs(a[3] - math.copysign(1.0, dot) * b[3]) < 1e-6:
                continue  # a split of one plane: not a roof line
        lines.append(e)
    lines = np.array(sorted(lines), dtype=np.int64).reshape(-1, 2)
    used = np.unique(lines)
    remap = np.full(len(verts), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return verts[used], remap[lines]
