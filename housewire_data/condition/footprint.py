"""The footprint of a house: the area and aspect ratio of its exterior
outline, from the builder's outline or from a wireframe's exterior walls."""

from __future__ import annotations

import numpy as np

from housewire_data.format.house import SEMANTIC_EXTERIOR

__all__ = ["PIXELS_PER_UNIT", "outline_footprint", "shoelace_area", "wireframe_footprint"]

#: RPLAN pixels per normalized unit (docs/format.md: x = (col - cx) / 128).
PIXELS_PER_UNIT = 128.0


def _aspect(xy: np.ndarray) -> float:
    extent = xy.max(axis=0) - xy.min(axis=0)
    short = float(extent.min())
    return float(extent.max()) / short if short > 0 else float("inf")


def shoelace_area(xy: np.ndarray) -> float:
    """The area a closed polygon encloses (the shoelace formula).

    Parameters
    ----------
    xy : (K, 2) float
        The corners in order, either orientation (the columns may be (y, x)).
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def outline_footprint(outline_xy: np.ndarray) -> tuple[float, float]:
    """Area and aspect ratio of a closed outline.

    Parameters
    ----------
    outline_xy : (K, 2) float
        The corners in order (pixels for the builder).

    Returns
    -------
    area : float
        Shoelace area, in the square of the outline's unit.
    aspect : float
        Long side over short side of the bounding box, >= 1.
    """
    xy = np.asarray(outline_xy, dtype=np.float64).reshape(-1, 2)
    return shoelace_area(xy), _aspect(xy)


def wireframe_footprint(vertices: np.ndarray, lines: np.ndarray, semantic: np.ndarray) -> tuple[float, float] | None:
    """Area (square RPLAN pixels) and aspect ratio of a wireframe's exterior.

    The exterior segments are projected on the ground plane (the verticals
    vanish, the floor and ceiling rings coincide) and polygonized; the area
    is that of the union of the faces they bound.

    Parameters
    ----------
    vertices : (V, 3) float
        Normalized coordinates.
    lines : (L, 2) int
    semantic : (L,) uint8

    Returns
    -------
    (area, aspect) or None
        None where the exterior walls bound no area.
    """
    import shapely

    ext = np.asarray(lines)[np.asarray(semantic) == SEMANTIC_EXTERIOR]
    if not len(ext):
        return None
    xy = np.asarray(vertices, dtype=np.float64)[:, :2] * PIXELS_PER_UNIT
    seg = xy[ext]  # (E, 2, 2)
    seg = seg[np.linalg.norm(seg[:, 0] - seg[:, 1], axis=1) > 1e-9]
    if not len(seg):
        return None
    merged = shapely.union_all(shapely.linestrings(seg))  # nodes the rings and drops duplicates
    faces = shapely.polygonize(shapely.get_parts(merged))
    area = float(shapely.union_all(shapely.get_parts(faces)).area) if not faces.is_empty else 0.0
    if area <= 0:
        return None
    return area, _aspect(seg.reshape(-1, 2))
