"""Which corners keep a way to close an outline round no earlier room (numpy, no torch).

:func:`~.grammar.line_moves` keeps a corner where a path of free pixels
still leads back to the outline's start. A room's ring must also enclose no
earlier room, and where an earlier room is an *island* of the free space
(no chain of blocked pixels joins it to the grid's border) a path round one
side of it closes a ring round it and a path round the other side does not.
This module tells them apart by parity:

* each island ``j`` gets a *ray*: from its top-left pixel ``(y_j, x_j)``
  straight up, between columns ``x_j`` and ``x_j + 1``; a ring (through
  pixel centres) encloses the island exactly when it crosses the ray an odd
  number of times, that is, when an odd number of its steps along a row
  ``y < y_j`` join columns ``x_j`` and ``x_j + 1``;
* a walker carries the crossings of everything drawn so far as bits
  (:func:`crossings`), and a corner is kept where a path from it reaches the
  outline's target with every bit even (:func:`parity_moves`): the free
  pixels are labelled with the rays' edges cut, the parts are joined across
  the cut edges in a union-find that keeps each part's parity against its
  root and the parities of the cycles closed (a GF(2) span), and the
  stretch of the pen's line beyond the new corner and behind the pen join
  the parts they touch, as in :func:`~.grammar.line_moves`.

A blocked blob joined to the border (the grid outside the exterior, the
rows above the outline's first corner, a room against the exterior's wall)
can never be inside a ring, so it gets no ray.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

__all__ = ["island_rays", "crossings", "ray_prefix", "parity_moves"]

_EIGHT = np.ones((3, 3), bool)


def island_rays(walkable: np.ndarray) -> np.ndarray:
    """The rays of the blocked islands of a grid.

    Parameters
    ----------
    walkable : (H, W) bool
        Where an outline may run (``[row, col]``), its own pixels included.

    Returns
    -------
    (K, 2) int64
        Per island (an 8-connected blob of blocked pixels touching no side of
        the grid), its top-left pixel ``(row, col)``: its ray runs up from
        there between columns ``col`` and ``col + 1``; in row-major order.
    """
    lab, n = ndimage.label(~walkable, structure=_EIGHT)
    if n == 0:
        return np.zeros((0, 2), np.int64)
    edge = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    rays = []
    for sl, k in zip(ndimage.find_objects(lab), range(1, n + 1)):
        if k in edge:
            continue
        top = sl[0].start
        col = sl[1].start + int(np.argmax(lab[top, sl[1]] == k))
        rays.append((top, col))
    return np.array(sorted(rays), np.int64).reshape(-1, 2)


def ray_prefix(rays: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(H, W) int64: per pixel ``(y, x)``, the rays a walk along row ``y`` from column 0 to ``x`` crosses
    (bits); a side from ``a`` to ``b`` crosses ``prefix[y, a] ^ prefix[y, b]``."""
    out = np.zeros(shape, np.int64)
    for j, (ry, rx) in enumerate(rays):
        out[:ry, rx + 1:] ^= 1 << j
    return out


def crossings(rays: np.ndarray, corners) -> int:
    """The rays an open rectilinear path crosses an odd number of times (bit ``j``: ray ``j``).

    Parameters
    ----------
    rays : (K, 2) int64
        :func:`island_rays`.
    corners : sequence of (col, row)
        The path's corners in order (pixel indices).

    Returns
    -------
    int
        The parity bits.
    """
    bits = 0
    for (xa, ya), (xb, yb) in zip(corners[:-1], corners[1:]):
        if ya != yb:
            continue
        a, b = sorted((xa, xb))
        for j, (ry, rx) in enumerate(rays):
            if ya < ry and a <= rx < b:
                bits ^= 1 << j
    return bits


class _XorUnion:
    """Union-find whose nodes carry a parity (bits) against their root, and whose roots the parities of the
    cycles closed in their part (a GF(2) basis, one vector per leading bit)."""

    def __init__(self, n: int):
        self.parent = list(range(n))
        self.pot = [0] * n
        self.basis: dict[int, dict[int, int]] = {}

    def copy(self) -> "_XorUnion":
        out = _XorUnion.__new__(_XorUnion)
        out.parent, out.pot = list(self.parent), list(self.pot)
        out.basis = {k: dict(v) for k, v in self.basis.items()}
        return out

    def find(self, a: int) -> tuple[int, int]:
        path = []
        while self.parent[a] != a:
            path.append(a)
            a = self.parent[a]
        acc = 0
        for v in reversed(path):  # from the root down: compress, keeping each node's parity to the root
            acc ^= self.pot[v]
            self.pot[v], self.parent[v] = acc, a
        return a, (self.pot[path[0]] if path else 0)

    def _reduce(self, root: int, v: int) -> int:
        basis = self.basis.get(root, {})
        while v:
            top = v.bit_length() - 1
            if top not in basis:
                return v
            v ^= basis[top]
        return 0

    def _add(self, root: int, v: int) -> None:
        v = self._reduce(root, v)
        if v:
            self.basis.setdefault(root, {})[v.bit_length() - 1] = v

    def union(self, a: int, b: int, w: int) -> None:
        """Join ``a`` and ``b``: a walker's bits change by ``w`` going from ``a`` to ``b``."""
        ra, pa = self.find(a)
        rb, pb = self.find(b)
        if ra == rb:
            self._add(ra, pa ^ pb ^ w)
            return
        self.parent[rb], self.pot[rb] = ra, pa ^ pb ^ w
        for v in self.basis.pop(rb, {}).values():
            self._add(ra, v)

    def reaches(self, a: int, b: int, bits: int) -> bool:
        """Whether a walker at ``a`` holding ``bits`` can be at ``b`` holding none."""
        ra, pa = self.find(a)
        rb, pb = self.find(b)
        return ra == rb and self._reduce(ra, bits ^ pa ^ pb) == 0


def _cut_labels(rest: np.ndarray, rays: np.ndarray) -> tuple[np.ndarray, int, list[tuple[int, int, int]]]:
    """Label ``rest`` (4-connected) with the rays' edges cut; return the labels, their count and the cut
    edges ``(label west, label east, bits)`` that join two labelled pixels."""
    H, W = rest.shape
    cols = np.unique(rays[:, 1])
    cols = cols[cols + 1 < W]
    rows = np.arange(H)
    height = {int(x): int(rays[rays[:, 1] == x, 0].max()) for x in cols}
    blocks, start = [], 0
    for x in cols:  # a column inserted between x and x + 1: open below the highest ray there
        blocks.append(rest[:, start:x + 1])
        blocks.append((rest[:, x] & rest[:, x + 1] & (rows >= height[int(x)]))[:, None])
        start = x + 1
    blocks.append(rest[:, start:])
    wide, n = ndimage.label(np.concatenate(blocks, axis=1))
    lab = wide[:, np.arange(W) + np.searchsorted(cols, np.arange(W), side="left")]
    edges = set()
    for x in cols:
        ys = np.nonzero(rest[:height[int(x)], x] & rest[:height[int(x)], x + 1])[0]
        for y in ys:
            bits = 0
            for j in np.nonzero(rays[:, 1] == x)[0]:
                if y < rays[j, 0]:
                    bits |= 1 << int(j)
            edges.add((int(lab[y, x]), int(lab[y, x + 1]), bits))
    return lab, n, sorted(edges)


def parity_moves(walk: np.ndarray, rays: np.ndarray, bits: int, r: int, c: int, lo: int, hi: int,
                 along_row: bool, target: tuple[int, int]) -> np.ndarray:
    """Which moves of the pen keep a way back to ``target`` that closes round no island.

    The pen at ``(r, c)`` holds ``bits`` (:func:`crossings` of the outline
    drawn so far) and moves along its row (``along_row``) to a column
    ``x`` of ``lo .. hi``, or along its column to a row ``x``; from the new
    corner the next side turns off the line. A move is kept where a
    4-connected path of ``walk`` pixels, not over the side just drawn, leads
    from a pixel beside the new corner to ``target`` holding no bit (the
    ring then closed crosses every ray an even number of times). Moves this
    cannot judge exactly are kept (where ``target`` lies on the pen's line,
    and, along a row, the corner in the target's column:
    :func:`~.grammar.line_moves` judges those).

    Parameters
    ----------
    walk : (H, W) bool
        Where the outline may still run (``[row, col]``; the pen's pixel not).
    rays : (K, 2) int64
        :func:`island_rays` of the outline's walkable grid.
    bits : int
        The pen's parity bits.
    r, c : int
        The pen.
    lo, hi : int
        The free stretch of the pen's line round it (columns along a row, rows along a column).
    along_row : bool
        The move runs along the pen's row (False: its column).
    target : (int, int)
        The pixel ``(row, col)`` below the outline's first corner.

    Returns
    -------
    (hi - lo + 1,) bool
        Per move ``lo .. hi`` (the pen's own False).
    """
    n_moves = hi - lo + 1
    ok = np.ones(n_moves, bool)
    at = c if along_row else r  # the pen: in lo .. hi, or just before lo (an outline's first side)
    if lo <= at <= hi:
        ok[at - lo] = False
    if not len(rays):
        return ok
    H, W = walk.shape
    tr, tc = target
    if (tr == r and lo <= tc <= hi) if along_row else (tc == c and lo <= tr <= hi):
        return ok  # the target on the pen's line: line_moves' cases
    rest = walk.copy()
    us = np.arange(lo, hi + 1)
    if along_row:
        rest[r, lo:hi + 1] = False
    else:
        rest[lo:hi + 1, c] = False
    if not rest[tr, tc]:
        return ok  # line_moves keeps none
    lab, n, cut = _cut_labels(rest, rays)
    base = _XorUnion(n + 3)
    for a, b, w in cut:
        base.union(a, b, w)
    t_node = int(lab[tr, tc])
    # per stretch pixel: its parity against the line's column (row) 0, and its two side neighbours' labels
    # with the bits of the step into each
    if along_row:
        row = ray_prefix(rays, (H, W))[r]
        along = row[us]
        sides = [(lab[r - 1, us] if r > 0 else np.zeros(n_moves, int), np.zeros(n_moves, np.int64)),
                 (lab[r + 1, us] if r + 1 < H else np.zeros(n_moves, int), np.zeros(n_moves, np.int64))]
    else:
        along = np.zeros(n_moves, np.int64)
        sides = []
        for dx in (-1, 1):
            x = c + dx
            if not 0 <= x < W:
                sides.append((np.zeros(n_moves, int), np.zeros(n_moves, np.int64)))
                continue
            step = np.zeros(n_moves, np.int64)
            for j, (ry, rx) in enumerate(rays):
                if rx == min(c, x):
                    step[us < ry] ^= 1 << j
            sides.append((lab[us, x], step))
    at_bits = bits ^ int(row[at]) if along_row else bits
    behind_node, beyond_node = n + 1, n + 2
    k = at - lo  # the pen's index on the stretch

    def touch(uf: _XorUnion, node: int, i: int) -> None:
        for labs, step in sides:
            if labs[i] > 0:
                uf.union(node, int(labs[i]), int(along[i] ^ step[i]))

    for sign in (1, -1):
        order = range(n_moves - 1, max(k, -1), -1) if sign > 0 else range(0, min(k, n_moves))
        if not len(order):
            continue
        uf = base.copy()
        for i in (range(0, max(k, 0)) if sign > 0 else range(max(k + 1, 0), n_moves)):
            touch(uf, behind_node, i)  # the stretch behind the pen
        for i in order:  # from the far end towards the pen: the stretch beyond the new corner grows
            if not (along_row and lo + i == tc):  # (line_moves' exception: kept)
                corner_bits = at_bits ^ int(along[i])
                ok[i] = any(labs[i] > 0 and uf.reaches(int(labs[i]), t_node, corner_bits ^ int(step[i]))
                            for labs, step in sides)
            touch(uf, beyond_node, i)
    return ok
