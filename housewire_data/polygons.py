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

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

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


def _normal(d: tuple[int, int]) -> tuple[int, int]:
    # inward normal of an edge walked with the inside on the right
    return (d[1], -d[0])


def trace_outline(mask: np.ndarray) -> np.ndarray:
    """Corners of the outer boundary of a 4-connected mask, in pixel-index convention.

    Parameters
    ----------
    mask : (H, W) bool
        One 4-connected region without holes.

    Returns
    -------
    (K, 2) float64
        ``(row, col)`` of each corner.
    """
    m = np.pad(mask.astype(bool), 1)
    a, b, c, d = m[:-1, :-1], m[:-1, 1:], m[1:, :-1], m[1:, 1:]
    s = a.astype(np.int8) + b + c + d
    corner = (s == 1) | (s == 3) | ((s == 2) & (a == d))
    ys, xs = np.nonzero(corner)
    rows: dict[int, np.ndarray] = {}
    cols: dict[int, np.ndarray] = {}
    order = np.lexsort((xs, ys))
    ys, xs = ys[order], xs[order]
    for y in np.unique(ys):
        rows[int(y)] = xs[ys == y]
    for x in np.unique(xs):
        cols[int(x)] = np.sort(ys[xs == x])

    def outgoing(y: int, x: int, incoming: tuple[int, int] | None) -> tuple[int, int]:
        A, B, C, D = a[y, x], b[y, x], c[y, x], d[y, x]
        options = []
        if D and not B:
            options.append(_E)
        if C and not D:
            options.append(_S)
        if A and not C:
            options.append(_W)
        if B and not A:
            options.append(_N)
        if len(options) == 1 or incoming is None:
            return options[0]
        # a diagonal touch: turn right, keeping the two pixels apart (4-connectivity)
        right = (incoming[1], -incoming[0])
        return right if right in options else options[0]

    # start at the first corner in raster order: its only way out is east
    y0, x0 = int(ys[0]), int(xs[0])
    y, x, inc = y0, x0, None
    pts: list[tuple[int, int, tuple[int, int], tuple[int, int]]] = []
    first_out = None
    for _ in range(4 * len(ys) + 4):
        out = outgoing(y, x, inc)
        if inc is not None:
            pts.append((y, x, inc, out))
        else:
            first_out = out
        if out in (_E, _W):
            line = rows[y]
            k = np.searchsorted(line, x)
            nx = int(line[k + 1]) if out == _E else int(line[k - 1])
            y, x = y, nx
        else:
            line = cols[x]
            k = np.searchsorted(line, y)
            ny = int(line[k + 1]) if out == _S else int(line[k - 1])
            y, x = ny, x
        inc = out
        if (y, x) == (y0, x0):
            pts.append((y, x, inc, first_out))
            break
    else:  # pragma: no cover - a closed lattice boundary always returns
        raise RuntimeError("outline tracing did not close")
    # rotate so the start corner comes first
    pts = pts[-1:] + pts[:-1]
    out = np.empty((len(pts), 2), dtype=np.float64)
    for i, (y, x, inc, o) in enumerate(pts):
        n1, n2 = _normal(inc), _normal(o)
        # lattice point (y, x) is the top-left corner of pixel (y, x)
        out[i] = (y + 0.5 * (n1[0] + n2[0]) - 0.5, x + 0.5 * (n1[1] + n2[1]) - 0.5)
    return out


def _area_perimeter(v: np.ndarray) -> tuple[float, float]:
    x, y = v[:, 1], v[:, 0]
    area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
    perim = float(np.abs(np.diff(np.vstack([v, v[:1]]), axis=0)).sum())
    return area, perim


def mask_outline(mask: np.ndarray, offset: tuple[int, int] = (0, 0)) -> Outline:
    """The outer outline of a mask's largest 4-connected piece (holes are ignored:
    only the outer boundary is traced).

    Parameters
    ----------
    mask : (H, W) bool
    offset : (row, col)
        Added to the result (for masks cropped out of a larger image).
    """
    lab, n = ndimage.label(mask)
    if n == 0:
        raise ValueError("empty mask")
    if n > 1:
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        piece = lab == int(np.argmax(sizes))
    else:
        piece = mask.astype(bool)
    verts = trace_outline(piece)
    # pixels enclosed by a rectilinear pixel-index outline: area + perimeter / 2 + 1 (Pick)
    area, perim = _area_perimeter(verts)
    holes = int(round(area + perim / 2 + 1)) - int(piece.sum())
    verts += np.asarray(offset, dtype=np.float64)
    return Outline(vertices=verts, pieces=int(n), holes_filled=holes)
