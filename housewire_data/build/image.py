"""Outlines to an RPLAN plan image: the inverse of the builder's outline stage.

The exterior outline's polygon (pixel-index convention: the pixels inside or
on the ring) becomes the 3-pixel exterior wall (boundary 127, category 14)
around the inside (255; category 16, interior wall, where no room is); each
room's polygon becomes instance ``k`` of its category. Reading the image
back (:func:`~.house.build_house`) traces the same outlines: the exterior
through the outermost wall pixels, each room through its outermost pixels.
No front door is drawn (the format lets a plan have none).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from housewire_data.format.files import atomic_write_bytes
from housewire_data.plans.codes import BOUNDARY_EXTERIOR_WALL, EXTERIOR_WALL, EXTERNAL_AREA, INSIDE, INTERIOR_WALL
from housewire_data.plans.rplan import encode_png

__all__ = ["ring_pixels", "outlines_image", "write_outlines_image"]

#: The exterior wall's thickness in pixels (as measured on real plans).
WALL = 3


def ring_pixels(ring: np.ndarray, size: int = 256) -> np.ndarray:
    """The pixels (size, size) ``[row, col]`` inside or on a simple pixel-index ring (K, 2) ``(col, row)``.

    A rectilinear ring of integer corners (every plan outline) is filled by
    scanline parity: its sides' pixels, and those whose leftward ray crosses
    an odd number of its vertical sides (each side counted over rows
    ``[min, max)``, so a ray through a corner counts once); any other ring
    through shapely's point-in-polygon test, which gives the same pixels.
    """
    p = np.asarray(ring)
    q = np.roll(p, -1, 0)
    if np.issubdtype(p.dtype, np.integer) and ((p[:, 0] == q[:, 0]) | (p[:, 1] == q[:, 1])).all():
        return _rectilinear_pixels(p.astype(np.int64), q.astype(np.int64), size)
    return _shapely_pixels(p, size)


def _rectilinear_pixels(p: np.ndarray, q: np.ndarray, size: int) -> np.ndarray:
    out = np.zeros((size, size), bool)
    lo, hi = p.min(0), p.max(0)
    c0, r0 = int(lo[0]), int(lo[1])
    box = np.zeros((int(hi[1]) - r0 + 1, int(hi[0]) - c0 + 2), np.int8)
    for (x1, y1), (x2, y2) in zip(p.tolist(), q.tolist()):
        if x1 == x2 and y1 != y2:  # a vertical side: toggles the columns right of it on its rows [min, max)
            a, b = sorted((y1, y2))
            box[a - r0:b - r0, x1 - c0 + 1] ^= 1
    inside = (np.cumsum(box, 1) % 2).astype(bool)[:, :-1]
    for (x1, y1), (x2, y2) in zip(p.tolist(), q.tolist()):  # and the sides themselves
        a, b = sorted((y1, y2))
        e, f = sorted((x1, x2))
        inside[a - r0:b - r0 + 1, e - c0:f - c0 + 1] = True
    out[r0:r0 + inside.shape[0], c0:c0 + inside.shape[1]] = inside
    return out


def _shapely_pixels(ring: np.ndarray, size: int) -> np.ndarray:
    import shapely

    p = np.asarray(ring, np.float64)
    out = np.zeros((size, size), bool)
    lo, hi = np.floor(p.min(0)).astype(int), np.ceil(p.max(0)).astype(int)
    poly = shapely.Polygon(p)
    shapely.prepare(poly)
    rows, cols = np.mgrid[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1]
    out[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1] = shapely.intersects_xy(poly, cols.astype(float), rows.astype(float))
    return out


def outlines_image(exterior: np.ndarray, rooms: list[tuple[np.ndarray, int]]) -> np.ndarray:
    """An RPLAN image of a plan's outlines (see the module docstring).

    Parameters
    ----------
    exterior : (K, 2) int
        ``(col, row)`` corners of the exterior outline on the 256 x 256 grid.
    rooms : list of ((K_i, 2) int, int)
        Each room's corners and its RPLAN code; rooms do not overlap.

    Returns
    -------
    (256, 256, 4) uint8
        Boundary, category, instance, inside.
    """
    house = ring_pixels(exterior)
    inside = ndimage.binary_erosion(house, np.ones((3, 3), bool), iterations=WALL)
    wall = house & ~inside
    boundary = np.where(wall, BOUNDARY_EXTERIOR_WALL, 0).astype(np.uint8)
    category = np.full(house.shape, EXTERNAL_AREA, np.uint8)
    category[inside] = INTERIOR_WALL
    category[wall] = EXTERIOR_WALL
    instance = np.zeros(house.shape, np.uint8)
    for k, (ring, code) in enumerate(rooms, 1):
        room = ring_pixels(ring)
        instance[room] = k
        category[room] = code
    return np.stack([boundary, category, instance, np.where(inside, INSIDE, 0).astype(np.uint8)], -1)


def write_outlines_image(path, exterior: np.ndarray, rooms: list[tuple[np.ndarray, int]]) -> None:
    """:func:`outlines_image` written as an RPLAN PNG at ``path`` (atomically)."""
    atomic_write_bytes(path, encode_png(outlines_image(exterior, rooms)))
