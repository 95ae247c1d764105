"""What a plan sequence may say next: the sampler's mask (numpy, no torch).

:class:`PlanGrammar` follows one sequence token by token and allows only
tokens that keep it a plan the builder can raise:

* every outline is a simple rectilinear ring walked canonically: its first
  corner is its smallest ``(row, col)`` (no later corner above it, none left
  of it on its row), its first side goes east, a side never runs over a
  pixel of the outline drawn so far, and it may close (a type or end token)
  only where the implied last corner and the two closing sides are free;
* no walk is led into a dead end: a corner is allowed only where a path of
  free pixels still leads from it, turning off the side just drawn, back to
  the pixel below the outline's first corner (:func:`line_moves`), so every
  outline begun can be closed; a room begins only at the top-left corner of
  a free 4 x 4 pixel block, where at least its square closes round 16 pixels,
  and an outline is followed by a room only where such a block is left;
* a room lies inside the exterior (its sides run over pixels of the
  exterior's polygon, boundary included) and outside every earlier room (it
  closes only where its ring holds no pixel of one), and no walk is led
  where every way to close would ring an earlier room: a corner is kept
  only where a way back crosses each earlier room's ray an even number of
  times (:func:`~.enclosure.parity_moves`);
* with ``asked`` (a condition's room program, ``{class: count}`` over
  :data:`~housewire_data.condition.ROOM_CLASSES`): a room type is masked once
  any asked class it counts for has its rooms, and the end token until every
  asked class has them (so the program is obeyed by construction); while
  asked rooms are missing, a room of another type only where they still fit
  after it;
* a room encloses at least ``min_room_pixels`` pixels (the builder drops
  smaller rooms of a plan, so a plan written as an RPLAN image builds into
  the same house), and in a small pocket of free space a room's walk is not
  led where every way to close encloses fewer (:func:`~.pocket.pocket_moves`);
* with ``footprint`` (a condition's bucket: ``small``, ``medium``,
  ``large``), the exterior closes only where its area falls in that bucket
  (:func:`~housewire_data.condition.vocabulary.footprint_bucket`, the
  measure ``hwire bench --conditions`` checks);
* the house stays under ``max_segments`` segments, as ``build-dataset``
  keeps houses (:meth:`PlanGrammar.corner_limit`); near an outline's corner
  limit only corners from which it can still close in time, round no
  earlier room, are kept (:func:`tokens_to_close`, per parity);
* the exterior stays ``margin`` pixels inside the grid (its eaves, and the
  house, then fit in [-1, 1]);
* the exterior is followed by at least one room, and the end token comes at
  ``max_tokens`` at the latest (forced: a plan then cut short is not raised).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from scipy import ndimage

from housewire_data.build.image import ring_pixels
from housewire_data.condition.footprint import outline_footprint
from housewire_data.condition.vocabulary import FOOTPRINT_BUCKETS, ROOM_CLASS_CODES, footprint_bucket

from .enclosure import island_rays, parity_moves, ray_prefix
from .outlines import GRID
from .pocket import pocket_moves
from .pocket import ring_pixel_count as _pixels
from .tokens import END, N_TYPES, TYPE_BASE, VOCAB

__all__ = ["PlanGrammar", "fill_ring", "line_moves", "tokens_to_close", "BUDGET_WATCH", "MAX_PARITY_RAYS"]


def fill_ring(corners: np.ndarray) -> np.ndarray:
    """The pixels (GRID, GRID) ``[row, col]`` inside or on a ring (K, 2) ``(col, row)``."""
    return ring_pixels(corners, GRID)


def _run(line: np.ndarray, at: int) -> tuple[int, int]:
    """The free stretch of a line (bool) around ``at`` (not counted): its first and last index."""
    lo = at
    while lo - 1 >= 0 and line[lo - 1]:
        lo -= 1
    hi = at
    while hi + 1 < len(line) and line[hi + 1]:
        hi += 1
    return lo, hi


def line_moves(avail: np.ndarray, r: int, c: int, lo: int, hi: int, target: tuple[int, int],
               along_row: bool = True) -> np.ndarray:
    """Which moves of the pen along row ``r`` keep a way back to ``target``.

    The pen is at ``(r, c)`` and may move along row ``r`` to any column of
    ``lo .. hi`` (the free stretch round ``c``); from its new corner the next
    side turns off the row (up or down). A move to ``x`` is kept if a
    4-connected path of ``avail`` pixels, not over the side ``c .. x`` just
    drawn, leads from ``(r - 1, x)`` or ``(r + 1, x)`` to ``target``: any such
    path, its turns taken as corners, closes the ring, and where none exists
    no ring does, with one exception: a path running straight up from a
    corner in the target's column closes nothing (the ring's last corner is
    implied, so the side into the first corner must begin at a turn, not at
    a corner drawn), so from such a corner only a path that turns off the
    column below the target counts (:func:`_turns_off`). A move along a
    column is this on the transposed arrays (``along_row`` False: no
    exception, a path along the target's row closes the ring).

    Parameters
    ----------
    avail : (H, W) bool
        Where the outline may still run (``[row, col]``; the pen's pixel not).
    r, c : int
        The pen.
    lo, hi : int
        The free stretch of row ``r`` round ``c`` (``c`` itself excluded).
    target : (int, int)
        The pixel ``(row, col)`` below the outline's first corner.
    along_row : bool
        A move along a row of the plan (False: along a column, the arrays
        transposed).

    Returns
    -------
    (hi - lo + 1,) bool
        For columns ``lo .. hi`` (``c`` False).
    """
    H, W = avail.shape
    rest = avail.copy()
    rest[r, lo:hi + 1] = False
    lab, n = ndimage.label(rest)
    xs = np.arange(lo, hi + 1)
    none = np.zeros(len(xs), lab.dtype)
    up = lab[r - 1, lo:hi + 1] if r > 0 else none
    down = lab[r + 1, lo:hi + 1] if r + 1 < H else none
    # The stretch's pixels not under the new side still join the parts they touch: on the far side of
    # the new corner (beyond x), and on the near side of the pen (behind c). Per part: the farthest column
    # east of c, and west of c, where it touches the stretch.
    east = np.full(n + 1, -1, np.int64)
    west = np.full(n + 1, W, np.int64)
    for side in (up, down):
        np.maximum.at(east, side[xs > c], xs[xs > c])
        np.minimum.at(west, side[xs < c], xs[xs < c])
    east[0], west[0] = -1, W
    tr, tc = target
    on_line = tr == r and lo <= tc <= hi
    if on_line:  # the target is a pixel of the stretch: reached along it, or from its two sides off the row
        near = [lab[q, tc] for q in (r - 1, r + 1) if 0 <= q < H]
        near = np.unique([v for v in near if v > 0]).astype(np.int64)
    elif 0 <= tr < H and 0 <= tc < W and avail[tr, tc]:
        near = np.array([lab[tr, tc]], np.int64)
    else:
        return np.zeros(len(xs), bool)
    ok = np.zeros(len(xs), bool)
    for sign in (1, -1):  # moves east of c, then west
        go = xs > c if sign > 0 else xs < c
        if not go.any():
            continue
        far = east if sign > 0 else west  # a part reaches beyond x where far * sign > x * sign
        behind = (west < c) if sign > 0 else (east > c)  # a part touches the stretch behind the pen
        x = xs[go]
        t_far = (far[near][:, None] * sign > x * sign).any(0) if len(near) else np.zeros(len(x), bool)
        t_behind = bool(behind[near].any())
        if on_line:
            t_far |= tc * sign > x * sign
            t_behind |= tc * sign < c * sign
        # a part joining the stretch behind the pen to the stretch beyond x
        bridge = (far[behind] * sign).max(initial=-W) > x * sign
        for s_all in (np.where(xs == tc, 0, up) if along_row and not on_line else up, down):
            s = s_all[go]
            s_far = far[s] * sign > x * sign
            s_behind = behind[s]
            ok[go] |= (s > 0) & (np.isin(s, near) | (s_far & t_far) | (s_behind & t_behind)
                                 | (s_far & t_behind & bridge) | (s_behind & t_far & bridge))
    ok[xs == c] = False
    if along_row and not on_line and lo <= tc <= hi and tc != c and r > 0 and not ok[tc - lo]:
        ok[tc - lo] = _turns_off(avail, r, c, tc, tr)
    if on_line:  # a side over the target, or a corner on it, leaves no way in
        ok[((tc > c) & (xs >= tc)) | ((tc < c) & (xs <= tc))] = False
    return ok


def _turns_off(avail: np.ndarray, r: int, c: int, tc: int, tr: int) -> bool:
    """Whether, after a side along row ``r`` from column ``c`` to the target's column ``tc``, a path goes up
    that column and turns off it at some row ``q`` (``tr < q < r``) to reach the target ``(tr, tc)`` again from
    the side or from below (:func:`line_moves`' exception; exact, one labelling per row tried)."""
    side = avail.copy()
    a, b = sorted((c, tc))
    side[r, a:b + 1] = False
    for q in range(r - 1, tr, -1):
        if not side[q, tc]:
            return False
        side[q, tc] = False  # the side up the column, to the turn at row q
        exits = [(q, x) for x in (tc - 1, tc + 1) if 0 <= x < avail.shape[1] and side[q, x]]
        if not exits:
            continue
        lab, _ = ndimage.label(side)
        # the target is entered from a free neighbour: below it (the column above q), or beside it
        ins = {lab[y, x] for y, x in ((tr + 1, tc), (tr, tc - 1), (tr, tc + 1))
               if 0 <= x < avail.shape[1] and y < avail.shape[0] and lab[y, x] > 0}
        if any(lab[y, x] in ins for y, x in exits):
            return True
    return False


#: Within this many tokens of an outline's corner limit the grammar keeps only corners from which the
#: outline can still close in time (:func:`tokens_to_close`).
BUDGET_WATCH = 24
#: The corner budget counts per parity against at most this many islands' rays (2 ** this many copies of the
#: grid); beyond, it counts closings round islands too (a weaker lower bound).
MAX_PARITY_RAYS = 5
_ROW = np.array([[0, 0, 0], [1, 1, 1], [0, 0, 0]])
_COL = _ROW.T


def tokens_to_close(avail: np.ndarray, r0: int, c0: int, depth: int,
                    rays: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """How many more tokens an outline needs, at least, to close, per pixel the pen could stand on.

    The outline's first corner is ``(r0, c0)``; it closes (a type or end
    token) after a row token at a pen ``(r, c)``, ``r > r0``, ``c != c0``,
    whose row runs free to column ``c0`` and whose column ``c0`` runs free up
    to ``r0 + 1``. Each token moves the pen along a row or a column, the two
    in turn. The count ignores that the sides drawn on the way are no longer
    free, so it is a lower bound. With ``rays`` (:func:`~.enclosure.island_rays`)
    it counts per parity the pen holds (:func:`~.enclosure.crossings`) the
    tokens to a closing that rings no island (the ring's parity even).

    Parameters
    ----------
    avail : (H, W) bool
        Where the outline may still run (``[row, col]``).
    r0, c0 : int
        The outline's first corner.
    depth : int
        Count up to this many tokens; more is ``depth + 1``.
    rays : (K, 2) int64, optional
        The islands' rays, ``(row, col)`` in ``avail``'s frame.

    Returns
    -------
    across : (H, W) int64, or (2 ** K, H, W) with ``rays``
        With the pen at a pixel (holding the parity of the first index) and a side along its row next (after
        a row token): 0 where it closes.
    down : (H, W) int64, or (2 ** K, H, W) with ``rays``
        With a side along its column next (after a column token).
    """
    H, W = avail.shape
    far = depth + 1
    n_bits = 0 if rays is None else len(rays)
    B = 1 << n_bits
    prefix = ray_prefix(rays, (H, W)) if n_bits else np.zeros((H, W), np.int64)
    bits = np.arange(B)[:, None, None]
    rows, _ = ndimage.label(avail, structure=_ROW)
    cols, _ = ndimage.label(avail, structure=_COL)
    # a walker's state: (parity, pixel); along a row run its parity XOR the row's prefix stays, along a
    # column run its parity: the keys of the runs it may be anywhere on (label 0: no run)
    row_key = rows[None] * B + (bits ^ prefix[None])
    col_key = cols[None] * B + bits
    across = np.full((B, H, W), far, np.int64)
    down = np.full((B, H, W), far, np.int64)
    up = avail[:, c0].copy()
    up[:r0 + 1] = False
    open_up = np.zeros(H, bool)  # column c0 free from r0 + 1 down to this row
    open_up[r0 + 1:] = np.cumprod(up[r0 + 1:]).astype(bool)
    closes = (rows == np.where(open_up, rows[:, c0], -1)[:, None]) & (rows > 0)
    closes[:, c0] = False
    # it closes holding the parity that the closing side along its row to column c0 takes back to none
    front = closes[None] & (bits == (prefix ^ prefix[:, c0][:, None])[None])
    across[front] = 0
    for d in range(1, depth + 1):
        key, into = (col_key, down) if d % 2 else (row_key, across)
        hit = np.unique(key[front])
        front = np.isin(key, hit[hit >= B]) & (into == far)
        if not front.any():
            break
        into[front] = d
    return (across[0], down[0]) if rays is None else (across, down)


def _blocks(free: np.ndarray, k: int) -> np.ndarray:
    """(H - 1, W - 1) bool: the pixels that are the top-left corner of a free ``k`` x ``k`` block (k >= 2)."""
    n0, n1 = free.shape[0] - k + 1, free.shape[1] - k + 1
    out = np.ones((n0, n1), bool)
    for dr in range(k):
        for dc in range(k):
            out &= free[dr:dr + n0, dc:dc + n1]
    return np.pad(out, ((0, k - 2), (0, k - 2)))


class PlanGrammar:
    """The grammar state of one sequence (see the module docstring).

    Parameters
    ----------
    asked : mapping of str to int, optional
        The rooms asked per class (None: any).
    max_tokens, max_rooms, max_corners : int
        The model's limits (:class:`~.config.PlanModelConfig`).
    min_room_pixels : int
        A room closes only round this many pixels or more (the builder drops smaller rooms of a plan:
        :class:`~housewire_data.build.house.BuildParams`).
    footprint : str, optional
        The exterior's asked footprint bucket (None: any).
    margin : int
        The exterior keeps this many pixels from the grid's sides: the builder's eaves overhang it by 8
        pixels, and a house wider than the grid less both overhangs does not fit in [-1, 1].
    max_segments : int
        The builder keeps houses of fewer segments (:class:`~housewire_data.build.house.BuildParams`): an
        outline's corners are limited so that the house's segments stay below it (:meth:`corner_limit`).
    """

    def __init__(self, asked: Mapping[str, int] | None = None, max_tokens: int = 256, max_rooms: int = 24,
                 max_corners: int = 64, min_room_pixels: int = 16, footprint: str | None = None,
                 max_segments: int = 400, margin: int = 8):
        if footprint is not None and footprint not in FOOTPRINT_BUCKETS:
            raise ValueError(f"footprint {footprint!r}: expected one of {', '.join(FOOTPRINT_BUCKETS)}")
        self.footprint = footprint
        self.asked = [(np.asarray(ROOM_CLASS_CODES[k]), int(v)) for k, v in (asked or {}).items()]
        self.max_tokens, self.max_rooms, self.max_corners = max_tokens, max_rooms, max_corners
        self.max_segments = max_segments
        self.ext_corners = 0  # corners of the exterior, once closed
        self.room_corners = 0  # of the rooms closed
        self.min_room = min_room_pixels
        self.free = np.ones((GRID, GRID), bool)  # [row, col] where the current outline may run
        self._bounds = np.zeros((GRID, GRID), bool)  # and within the grid's margin
        self._bounds[margin:GRID - margin, margin:GRID - margin] = True
        self.tokens: list[int] = []
        self.counts = np.zeros(N_TYPES, np.int64)
        self.rooms = 0
        self.done = False
        self.cut = False  # ended where the grammar allowed no end (stuck, or at max_tokens): the plan is incomplete
        self._start_outline()

    def _start_outline(self) -> None:
        self.visited = np.zeros((GRID, GRID), bool)
        self.j = 0
        self.r0 = self.c0 = self.r = self.c = -1
        self.corners: list[tuple[int, int]] = []
        self._fill_key: tuple | None = None
        # where an outline may begin: a free 2 x 2 block for the exterior, 4 x 4 for a room (its 16 pixels)
        self._block = _blocks(self.free & self._bounds, 2 if self.rooms == 0 else 4)

    # ------------------------------------------------------------------ rules

    def closes_here(self) -> bool:
        """Whether the outline's implied last corner and its two closing sides are free here (its ring then
        closed; :meth:`allowed` asks more of a room's: its size, no earlier room inside)."""
        r, c, r0, c0 = self.r, self.c, self.r0, self.c0
        if self.done or self.j < 4 or self.j % 2 or r <= r0 or c == c0:
            return False
        ok = self.free & self._bounds & ~self.visited
        a, b = (c0, c - 1) if c0 < c else (c + 1, c0)
        return bool(ok[r, a:b + 1].all() and ok[r0 + 1:r, c0].all())

    def _closable(self) -> bool:
        r, c0 = self.r, self.c0
        if not self.closes_here():
            return False
        if self.rooms == 0:  # the exterior: of the asked footprint
            return self.footprint is None or footprint_bucket(
                *outline_footprint(np.asarray(self.corners + [(c0, r)]))) == self.footprint
        # a room encloses at least min_room pixels, and no pixel of an earlier room (a ring round one)
        return _pixels(self.corners + [(c0, r)]) >= self.min_room and not (self._filled() & ~self.free).any()

    def _filled(self) -> np.ndarray:
        """The pixels (GRID, GRID) of the outline closed here (cached per corner)."""
        key = (len(self.corners), self.r)
        if self._fill_key != key:
            self._fill_key, self._fill = key, fill_ring(np.asarray(self.corners + [(self.c0, self.r)]))
        return self._fill

    def _free_after(self) -> np.ndarray:
        """Where later rooms may be once the outline closes here: the exterior's polygon, or what the room leaves."""
        filled = self._filled()
        return filled if self.rooms == 0 else self.free & ~filled

    def _next_room_fits(self) -> bool:
        """Whether a room may still begin once the outline closes here (a free 4 x 4 block is left)."""
        return bool(_blocks(self._free_after(), 4).any())

    def corner_limit(self) -> int:
        """The most corners the outline being drawn may have: ``max_corners``, and few enough that the
        house stays under ``max_segments`` segments. A prism of ``K`` corners is ``3 K`` segments; a roof
        over an exterior of ``K`` corners is counted as ``4 K`` (the builder's hip, gable and mansard roofs
        over synthetic plans are 1.75 to 3.2 K); a room of 4 corners (12 segments) must still fit after
        the exterior, and after any outline each asked room still missing."""
        left = self.max_segments - 1 - self._segments(0)
        if self.rooms == 0:
            by_segments = (left - 12 * max(1, sum(n for _, n in self.asked))) // 7
        else:
            by_segments = (left - 12 * self._missing()) // 3
        return min(self.max_corners, by_segments)

    def _missing(self) -> int:
        """The asked rooms not yet begun (the room being drawn counts as begun)."""
        return sum(max(0, n - int(self.counts[codes].sum())) for codes, n in self.asked)

    def _segments(self, k: int) -> int:
        """The house's segments as :meth:`corner_limit` counts them once the outline drawn closes with ``k``
        corners."""
        ext = k if self.rooms == 0 else self.ext_corners
        return 7 * ext + 3 * (self.room_corners + (k if self.rooms else 0))

    def _room_after(self) -> bool:
        """Whether a room of 4 corners still fits the segments once the outline closes here."""
        return self._segments(self.j) + 12 <= self.max_segments - 1

    def _in_time(self, out: np.ndarray, moves: np.ndarray, where, across: bool, avail: np.ndarray) -> None:
        """Near the corner limit, drop the moves (``out[moves]``) after which the outline cannot close within
        it (:func:`tokens_to_close` over ``avail``, where the walk may run; ``where(moves)``: the new corners'
        ``(rows, cols)``; ``across``: a side along the row comes next). Where that would leave no move, only
        if the outline may close here."""
        left = self.corner_limit() - self.j - 1  # tokens after this move
        if left > BUDGET_WATCH:
            return
        keep = moves[out[moves]]
        if not len(keep):
            return
        y, x = where(keep)
        (top, left_col), (bottom, right_col) = self._box
        box = avail[top:bottom, left_col:right_col]  # the outline's walkable box: the same counts, cheaper
        r0, c0 = self.r0 - top, self.c0 - left_col
        if 0 < len(self._rays) <= MAX_PARITY_RAYS:
            rays = self._rays - (top, left_col)
            # the parity after the move: a side along the row (a column token, a column next) crosses rays
            after = self._bits ^ (self._prefix[y, self.c] ^ self._prefix[y, x] if not across else 0)
            need = tokens_to_close(box, r0, c0, left, rays)[0 if across else 1][after, y - top, x - left_col]
        else:
            need = tokens_to_close(box, r0, c0, left)[0 if across else 1][y - top, x - left_col]
        late = keep[need > left]
        if len(late) < len(keep) or self._closable():
            out[late] = False

    def _round_no_room(self, out: np.ndarray, moves: np.ndarray, walk: np.ndarray, lo: int, hi: int,
                       along_row: bool) -> None:
        """Drop the moves (``out[moves]``, ``moves`` = ``lo .. hi``) after which every way to close rings an
        earlier room (:func:`~.enclosure.parity_moves`)."""
        if len(self._rays) and out[moves].any():
            out[moves] &= parity_moves(walk, self._rays, self._bits, self.r, self.c, lo, hi, along_row,
                                       (self.r0 + 1, self.c0))

    def _big_enough(self, out: np.ndarray, moves: np.ndarray, walk: np.ndarray, along_row: bool) -> None:
        """In a small pocket, drop a room's moves (``out[moves]``) after which no ring closes round its least
        pixels (:func:`~.pocket.pocket_moves`)."""
        keep = moves[out[moves]]
        if self.rooms and len(keep):
            out[keep] = pocket_moves(walk, self._rays, self._bits, self.corners, self.r0, self.c0, keep,
                                     along_row, self.min_room)

    def _type_ok(self) -> np.ndarray:
        """(N_TYPES,) bool: the room types the next room may have. None beyond an asked class's count; and
        while asked rooms are missing, a type that counts for none of them only where the missing rooms still
        fit after it (rooms, tokens and segments, each room at its least: 4 corners)."""
        ok = np.ones(N_TYPES, bool)
        helps = np.zeros(N_TYPES, bool)
        for codes, n in self.asked:
            if self.counts[codes].sum() >= n:
                ok[codes] = False
            else:
                helps[codes] = True
        missing = self._missing()
        if missing and not self._rooms_fit(missing):
            ok &= helps
        return ok

    def _rooms_fit(self, more: int) -> bool:
        """Whether, once the outline closes here, a room and ``more`` rooms after it still fit the limits."""
        return (self.rooms + 1 + more <= self.max_rooms and len(self.tokens) + 6 + 5 * more < self.max_tokens
                and self._segments(self.j) + 12 * (1 + more) <= self.max_segments - 1)

    def _end_ok(self) -> bool:
        return self.rooms > 0 and not self._missing()

    def allowed(self) -> np.ndarray:
        """(VOCAB,) bool: the tokens allowed next."""
        out = np.zeros(VOCAB, bool)
        n = len(self.tokens)
        if self.done or n >= self.max_tokens - 1:
            out[END] = True
            return out
        j, r, c = self.j, self.r, self.c
        room_for_more = n + 3 < self.max_tokens and j < self.corner_limit()
        if j == 0:
            out[:GRID - 1] = self._block.any(1)
        elif j == 1:
            out[:GRID - 1] = self._block[self.r0]
        elif room_for_more and j % 2 == 0:  # a column: a side along row r
            fv = self.free & self._bounds & ~self.visited
            lo, hi = _run(fv[r], c)
            if j == 2 or r == self.r0:
                lo = max(lo, self.c0 + 1)
            cols = np.arange(lo, hi + 1)
            # one step ahead: from the new corner a vertical side must be possible
            down = fv[r + 1, cols] if r + 1 < GRID else np.zeros(len(cols), bool)
            up = fv[r - 1, cols] & ((r - 1 > self.r0) | (cols > self.c0)) if r - 1 >= self.r0 else False
            walk = fv & self._canon
            out[cols] = (down | up) & line_moves(walk, r, c, lo, hi, (self.r0 + 1, self.c0))
            self._round_no_room(out, cols, walk, lo, hi, True)
            self._big_enough(out, cols, walk, True)
            out[c] = False
            self._in_time(out, cols, lambda x: (np.full(len(x), r), x), False, walk)
        elif room_for_more:  # a row: a side along column c
            fv = self.free & self._bounds & ~self.visited
            lo, hi = _run(fv[:, c], r)
            lo = max(lo, self.r0 if c > self.c0 else self.r0 + 1)
            rows = np.arange(lo, hi + 1)
            # one step ahead: from the new corner a horizontal side (or the closing one) must be possible
            right = fv[rows, c + 1] if c + 1 < GRID else np.zeros(len(rows), bool)
            left = fv[rows, c - 1] & ((rows > self.r0) | (c - 1 > self.c0)) if c > 0 else False
            walk = fv & self._canon
            out[rows] = (right | left) & line_moves(walk.T, c, r, lo, hi, (self.c0, self.r0 + 1), False)
            self._round_no_room(out, rows, walk, lo, hi, False)
            self._big_enough(out, rows, walk, False)
            out[r] = False
            self._in_time(out, rows, lambda y: (y, np.full(len(y), c)), True, walk)
        if j >= 2 and self._closable():
            if (self.rooms < self.max_rooms and n + 6 < self.max_tokens and self._room_after()
                    and self._next_room_fits()):
                out[TYPE_BASE:TYPE_BASE + N_TYPES] = self._type_ok()
            out[END] = self._end_ok()
        if not out.any():
            out[END] = True  # stuck: the sequence ends here, unraisable
        return out

    # ------------------------------------------------------------------ state

    def push(self, token: int) -> None:
        """Follow the sequence by one token (after :meth:`allowed` allowed it, or a forced end)."""
        token = int(token)
        self.tokens.append(token)
        if self.done:
            return
        if token == END:
            self.cut = not self._end_ok() or not self._closable()
            self.done = True
            return
        if token >= TYPE_BASE:
            # the exterior's polygon is where rooms may be; a room's is where later rooms may not
            self.free = self._free_after()
            if self.rooms == 0:
                self.ext_corners = self.j
            else:
                self.room_corners += self.j
            self.counts[token - TYPE_BASE] += 1
            self.rooms += 1
            self._start_outline()
            return
        j = self.j
        if j == 0:
            self.r0 = token
        elif j == 1:
            self.c0 = self.c = token
            self.r = self.r0
            # the canonical walk stays below its first corner's row, and right of it on that row
            self._canon = np.zeros((GRID, GRID), bool)
            self._canon[self.r0 + 1:] = True
            self._canon[self.r0, self.c0 + 1:] = True
            # the earlier rooms a ring could close round, and the parity of the outline against their rays
            walkable = self.free & self._bounds & self._canon
            self._rays = island_rays(walkable) if self.rooms else np.zeros((0, 2), np.int64)
            self._prefix = ray_prefix(self._rays, walkable.shape)
            self._bits = 0
            ys, xs = np.nonzero(walkable)
            self._box = ((min(int(ys.min()), self.r0), min(int(xs.min()), self.c0)),
                         (int(ys.max()) + 1, int(xs.max()) + 1))
            self.visited[self.r, self.c] = True
            self.corners.append((self.c, self.r))
        elif j % 2 == 0:
            a, b = sorted((self.c, token))
            self.visited[self.r, a:b + 1] = True
            self._bits ^= int(self._prefix[self.r, self.c] ^ self._prefix[self.r, token])
            self.c = token
            self.corners.append((self.c, self.r))
        else:
            a, b = sorted((self.r, token))
            self.visited[a:b + 1, self.c] = True
            self.r = token
            self.corners.append((self.c, self.r))
        self.j += 1
