"""Rooms begun in a small pocket of free space: which corners still lead to a ring big enough (numpy, no torch).

A room must enclose at least ``min_room_pixels`` pixels (its ring
included), and :func:`~.grammar.line_moves` and
:func:`~.enclosure.parity_moves` see only whether some way back exists, not
how much it encloses. In a wide free space a big ring is always in reach;
in a pocket of a few dozen pixels a walk can be led where every way back
closes round too few. There the moves are judged by an exhaustive search
over the ways to close (:func:`pocket_moves`), each a sequence of corners
along free runs, as the grammar itself allows them; a search that grows
past its budget keeps the move (the rule refuses only what it has proven
cannot close big enough).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .enclosure import crossings

__all__ = ["POCKET_PIXELS", "SEARCH_BUDGET", "pocket_moves", "ring_pixel_count"]

#: Moves are searched only where the free pixels the walk can still reach number at most this many.
POCKET_PIXELS = 400
#: Corners tried per move before the search gives up and keeps the move.
SEARCH_BUDGET = 4000


def ring_pixel_count(corners) -> int:
    """The pixels a simple rectilinear ring of pixel-index corners ``(col, row)`` encloses, itself included
    (Pick's theorem: area + perimeter / 2 + 1)."""
    p = np.asarray(corners, np.int64)
    x, y = p[:, 0], p[:, 1]
    area = abs(int(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))) / 2
    return int(round(area + np.abs(np.roll(p, -1, 0) - p).sum() / 2 + 1))


class _Search:
    """One exhaustive search for a closing of at least ``need`` pixels and no parity bit."""

    def __init__(self, rest, rays, r0, c0, need, budget):
        self.rest, self.rays, self.r0, self.c0, self.need = rest, rays, r0, c0, need
        self.budget = budget
        self.H, self.W = rest.shape

    def closes_at(self, corners, bits) -> bool:
        """Whether the walk, its last side vertical to corner ``corners[-1]``, closes here round enough
        pixels and no island."""
        c, r = corners[-1]
        r0, c0 = self.r0, self.c0
        if r <= r0 or c == c0:
            return False
        a, b = sorted((c, c0))
        line = self.rest[r, a:b + 1].copy()
        line[c - a] = True  # the corner's own pixel is the closing side's first
        if not (line.all() and self.rest[r0 + 1:r, c0].all()):
            return False
        if len(self.rays) and bits ^ crossings(self.rays, [(c, r), (c0, r)]):
            return False
        return ring_pixel_count(corners + [(c0, r)]) >= self.need

    def walk(self, corners, bits, vertical) -> bool | None:
        """From the last corner, a side along its column (``vertical``) or row next: True where some way on
        closes, False where none does, None where the budget ran out."""
        self.budget -= 1
        if self.budget < 0:
            return None
        x, y = corners[-1]
        # no way back to the target from beside the pen: nothing on from here closes
        lab, _ = ndimage.label(self.rest)
        t = lab[self.r0 + 1, self.c0]
        beside = ((y - 1, x), (y + 1, x)) if vertical else ((y, x - 1), (y, x + 1))
        if t == 0 or not any(0 <= q[0] < self.H and 0 <= q[1] < self.W and lab[q] == t for q in beside):
            return False
        unknown = False
        for step in (-1, 1):
            if (vertical and not 0 <= y + step < self.H) or (not vertical and not 0 <= x + step < self.W):
                continue
            # the free run on this side, its far end first (longer sides, bigger rings: found sooner)
            line = self.rest[y + step::step, x] if vertical else self.rest[y, x + step::step]
            run = int(np.argmin(line)) if not line.all() else len(line)
            for v in [(y if vertical else x) + step * (i + 1) for i in range(run)][::-1]:
                if vertical:
                    lo, hi = sorted((y + step, v))
                    self.rest[lo:hi + 1, x] = False
                    nxt = corners + [(x, v)]
                    got = True if self.closes_at(nxt, bits) else self.walk(nxt, bits, False)
                    self.rest[lo:hi + 1, x] = True
                else:
                    lo, hi = sorted((x + step, v))
                    self.rest[y, lo:hi + 1] = False
                    nxt = corners + [(v, y)]
                    b = bits ^ crossings(self.rays, [(x, y), (v, y)]) if len(self.rays) else bits
                    got = self.walk(nxt, b, True)
                    self.rest[y, lo:hi + 1] = True
                if got:
                    return True
                unknown |= got is None
        return None if unknown else False


def _crop(walk, keep, corners, rays, r0, c0, moves, along_row):
    """``walk`` and the coordinates cut to the box of ``keep``'s pixels, the corners and the target below the
    first corner, one pixel round it (clipped to the grid)."""
    ys, xs = np.nonzero(keep)
    cs = np.asarray(corners)
    top = max(min(ys.min(initial=r0), cs[:, 1].min(), r0) - 1, 0)
    left = max(min(xs.min(initial=c0), cs[:, 0].min(), c0) - 1, 0)
    bottom = min(max(ys.max(initial=r0 + 1), cs[:, 1].max(), r0 + 1) + 2, walk.shape[0])
    right = min(max(xs.max(initial=c0), cs[:, 0].max(), c0) + 2, walk.shape[1])
    return (walk[top:bottom, left:right], [(x - left, y - top) for x, y in corners], rays - (top, left),
            r0 - top, c0 - left, moves - (left if along_row else top))


def pocket_moves(walk: np.ndarray, rays: np.ndarray, bits: int, corners, r0: int, c0: int, moves: np.ndarray,
                 along_row: bool, min_pixels: int, pocket: int = POCKET_PIXELS,
                 budget: int = SEARCH_BUDGET) -> np.ndarray:
    """Which moves of a room's pen, in a small pocket, still lead to a ring of at least ``min_pixels``.

    Parameters
    ----------
    walk : (H, W) bool
        Where the outline may still run (``[row, col]``; the pen's pixel not).
    rays : (K, 2) int64
        :func:`~.enclosure.island_rays` (a closing must cross each an even number of times).
    bits : int
        The pen's parity (:func:`~.enclosure.crossings` of the outline so far).
    corners : list of (col, row)
        The outline's corners so far, the pen last.
    r0, c0 : int
        The outline's first corner.
    moves : (M,) int64
        The moves to judge: columns along the pen's row (``along_row``), or rows along its column.
    along_row : bool
        The move runs along the pen's row (a column token); else along its column (a row token).
    min_pixels : int
        The least a ring may enclose.
    pocket, budget : int
        :data:`POCKET_PIXELS`, :data:`SEARCH_BUDGET`.

    Returns
    -------
    (M,) bool
        False where the search proved that no way on closes round ``min_pixels`` or more.
    """
    ok = np.ones(len(moves), bool)
    moves = np.asarray(moves)
    # everything runs on the box of the walk, the outline so far and its target (the same answers, cheaper)
    walk, corners, rays, r0, c0, moves = _crop(walk, walk, corners, rays, r0, c0, moves, along_row)
    c, r = corners[-1]
    lab, _ = ndimage.label(walk)
    near = [int(lab[q]) for q in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1))
            if 0 <= q[0] < walk.shape[0] and 0 <= q[1] < walk.shape[1] and lab[q] > 0]
    reach = np.isin(lab, near)
    if not near or int(reach.sum()) > pocket:
        return ok  # a wide free space: nothing to search
    # the search, on the box of the pocket the pen can still reach
    walk, corners, rays, r0, c0, moves = _crop(walk, reach, corners, rays, r0, c0, moves, along_row)
    c, r = corners[-1]
    for i, v in enumerate(moves):
        rest = walk.copy()
        if along_row:
            a, b = sorted((c, int(v)))
            rest[r, a:b + 1] = False
            new = (int(v), r)
        else:
            a, b = sorted((r, int(v)))
            rest[a:b + 1, c] = False
            new = (c, int(v))
        b_new = bits ^ crossings(rays, [(c, r), new]) if (along_row and len(rays)) else bits
        search = _Search(rest, rays, r0, c0, min_pixels, budget)
        ring = list(corners) + [new]
        if not along_row and search.closes_at(ring, b_new):
            continue
        ok[i] = search.walk(ring, b_new, along_row) is not False
    return ok
