"""Pixel masks to rectilinear outlines, in the pixel-index convention of the
published dataset.

The outline of a mask runs through its outermost pixels (pixel indices, not
pixel corners): exactly the polygon of the mask's pixel squares offset inward
by half a pixel with mitred corners, shifted by -0.5. We trace the corners of
the pixel-square polygon on the lattice (one vertex per corner, never one per
pixel) and move each corner by half the sum of the inward normals of its two
edges.
"""

from __future__ import annotations

from bisect import bisect_left
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from housewire_data.condition.footprint import shoelace_area

__all__ = ["Outline", "trace_outline", "mask_outline"]

# Directions as (dy, dx) in image coordinates (rows grow downwards).
_E, _S, _W, _N = (0, 1), (1, 0), (0, -1), (-1, 0)


@dataclass(frozen=True)
class Outline:
    """A rectilinear outline and what it took to get it.

    Attributes
    ----------
    vertices : (K, 2) float64
        ``(row, col)`` pixel-index coordinates, one per corner, traversed with
        the inside on the right (clockwise on screen).
    pieces : int
        4-connected pieces the mask had (only the largest is kept).
    holes_filled : int
        Pixels inside the outline that were not in the mask.
    """

    vertices: np.ndarray
    pieces: int
    holes_filled: int


def trace_outline(mask: np.ndarray) -> np.ndarray:
    """Corners of the outer boundary of a mask's first piece (in raster order),
    in pixel-index convention.

    Parameters
    ----------
    mask : (H, W) bool

    Returns
    -------
    (K, 2) float64
        ``(row, col)`` of each corner, walked with the inside on the right.
    """
    m = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2), dtype=np.uint8)  # a one-pixel frame (np.pad is slow)
    m[1:-1, 1:-1] = mask
    # the 2 x 2 window at each lattice point as 4 bits: a (up-left) 1, b (up-right) 2, c 4, d 8
    code = m[:-1, :-1] + 2 * m[:-1, 1:] + 4 * m[1:, :-1] + 8 * m[1:, 1:]
    corner = _IS_CORNER[code]
    ys, xs = np.nonzero(corner)  # raster order
    codes = code[ys, xs].tolist()
    ys_l, xs_l = ys.tolist(), xs.tolist()
    conf = {(y, x): c for y, x, c in zip(ys_l, xs_l, codes)}
    rows: dict[int, list[int]] = {}
    cols: dict[int, list[int]] = {}
    for y, x in zip(ys_l, xs_l):
        rows.setdefault(y, []).append(x)  # already sorted by x within a row
        cols.setdefault(x, []).append(y)  # rows come in order, so sorted too

    y0, x0 = ys_l[0], xs_l[0]
    y, x = y0, x0
    inc = None
    pts: list[tuple[int, int, tuple[int, int], tuple[int, int]]] = []
    first_out = None
    for _ in range(len(ys_l) + 1):
        options = _OUT[conf[(y, x)]]
        if len(options) == 1 or inc is None:
            out = options[0]
        else:  # a diagonal touch: turn right, keeping the two pixels apart (4-connectivity)
            right = (inc[1], -inc[0])
            out = right if right in options else options[0]
        if inc is None:
            first_out = out
        else:
            pts.append((y, x, inc, out))
        if out[0] == 0:
            line = rows[y]
            k = bisect_left(line, x)
            x = line[k + 1] if out[1] > 0 else line[k - 1]
        else:
            line = cols[x]
            k = bisect_left(line, y)
            y = line[k + 1] if out[0] > 0 else line[k - 1]
        inc = out
        if (y, x) == (y0, x0):
            pts.insert(0, (y, x, inc, first_out))
            break
    else:  # pragma: no cover - a closed lattice boundary always returns
        raise RuntimeError("outline tracing did not close")
    res = np.empty((len(pts), 2), dtype=np.float64)
    for i, (y, x, inc, o) in enumerate(pts):
        # lattice point (y, x) is the top-left corner of pixel (y, x); move it by half
        # the inward normals of its two edges, then by -0.5 to pixel indices
        res[i, 0] = y + 0.5 * (inc[1] + o[1]) - 0.5
        res[i, 1] = x - 0.5 * (inc[0] + o[0]) - 0.5
    return res


def _tables():
    is_corner = np.zeros(16, dtype=bool)
    outs = []
    for code in range(16):
        A, B, C, D = code & 1, code & 2, code & 4, code & 8
        s = sum(bool(v) for v in (A, B, C, D))
        is_corner[code] = s in (1, 3) or (s == 2 and bool(A) == bool(D))
        o = []
        if D and not B:
            o.append(_E)
        if C and not D:
            o.append(_S)
        if A and not C:
            o.append(_W)
        if B and not A:
            o.append(_N)
        outs.append(tuple(o))
    return is_corner, outs


_IS_CORNER, _OUT = _tables()


def _area_perimeter(v: np.ndarray) -> tuple[float, float]:
    # a rectilinear outline: its perimeter is the sum of the steps' lengths
    step = np.abs(np.roll(v, -1, axis=0) - v)
    return shoelace_area(v), float(step.sum())


def _enclosed(verts: np.ndarray) -> int:
    # pixels enclosed by a rectilinear pixel-index outline: area + perimeter / 2 + 1 (Pick)
    area, perim = _area_perimeter(verts)
    return int(round(area + perim / 2 + 1))


def mask_outline(mask: np.ndarray, offset: tuple[int, int] = (0, 0)) -> Outline:
    """The outer outline of a mask's largest 4-connected piece (holes are ignored:
    only the outer boundary is traced).

    Parameters
    ----------
    mask : (H, W) bool
    offset : (row, col)
        Added to the result (for masks cropped out of a larger image).
    """
    mask = mask.astype(bool, copy=False)
    total = int(mask.sum())
    if total == 0:
        raise ValueError("empty mask")
    verts = trace_outline(mask)  # the piece of the first pixel in raster order
    enclosed = _enclosed(verts)
    pieces = 1
    if total > enclosed:  # pixels outside the traced outline: the mask is in pieces
        lab, pieces = ndimage.label(mask)
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        piece = lab == int(np.argmax(sizes))
        verts = trace_outline(piece)
        enclosed, total = _enclosed(verts), int(piece.sum())
    verts += np.asarray(offset, dtype=np.float64)
    return Outline(vertices=verts, pieces=int(pieces), holes_filled=enclosed - total)
