"""Synthetic floor plans in exactly RPLAN's format: the built-in default and the test bed.

A plan is drawn on a local grid and then centred in the 256 x 256 image:

1. an exterior outline: a rectangle of odd sides with corner and edge notches (L, T, U,
   notched and stepped shapes, 4 to about 20 corners);
2. rooms by recursive splitting of the inside with 3-pixel interior walls, the
   largest room merged with a neighbour into a (usually non-rectangular)
   living room;
3. room types by size and position (living room, master and other bedrooms,
   kitchen, one or two bathrooms, sometimes a balcony, storage, dining room...);
4. interior doors (3 px thick, inside wall lines) along a spanning tree of the
   room adjacency, so every room is reachable, and a 3 x 13-15 px front door
   in the exterior wall of the living room.

Everything random comes from one ``numpy.random.Generator``; plan ``i`` of a
run with seed ``s`` uses ``default_rng([s, i])``, so plans are independent of
each other and the same seed gives the same bytes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import ndimage

from housewire_data.format.errors import GeometryError, UsageError
from housewire_data.format.files import atomic_write_bytes

from .codes import (
    BALCONY,
    BATHROOM,
    BOUNDARY_EXTERIOR_WALL,
    BOUNDARY_FRONT_DOOR,
    CHILD_ROOM,
    DINING_ROOM,
    ENTRANCE,
    EXTERIOR_WALL,
    EXTERNAL_AREA,
    FRONT_DOOR,
    GUEST_ROOM,
    INSIDE,
    INTERIOR_DOOR,
    INTERIOR_WALL,
    KITCHEN,
    LIVING_ROOM,
    MASTER_ROOM,
    SECOND_ROOM,
    STORAGE,
    STUDY_ROOM,
)
from .defects import add_defects
from .rplan import PLAN_SIZE, encode_png

__all__ = ["WALL", "OUTLINE_KINDS", "generate_plan", "synth_plans"]

#: Wall thickness in pixels (exterior and interior), as measured on RPLAN.
WALL = 3
OUTLINE_KINDS = ("rect", "L", "T", "U", "notched", "stepped")
_KIND_P = (0.22, 0.26, 0.12, 0.12, 0.16, 0.12)
_OTHER_TYPES = (SECOND_ROOM, CHILD_ROOM, GUEST_ROOM, DINING_ROOM, STUDY_ROOM)
_OTHER_P = (0.4, 0.22, 0.12, 0.13, 0.13)
_MIN_SIDE = 17  # smallest room side in pixels
_MIN_AREA = 380


class _Retry(Exception):
    """This draw failed a constraint; draw again."""


# --------------------------------------------------------------------------- outline


def _opened(mask: np.ndarray, k: int) -> np.ndarray:
    """Morphological opening by a k x k square (k odd), separably: O(pixels), not O(pixels k^2)."""
    m = mask.astype(np.uint8)
    for axis in (0, 1):
        m = ndimage.minimum_filter1d(m, k, axis=axis, mode="constant", cval=0)
    for axis in (0, 1):
        m = ndimage.maximum_filter1d(m, k, axis=axis, mode="constant", cval=0)
    return m.astype(bool)


def _odd(rng: np.random.Generator, lo: int, hi: int) -> int:
    """An odd integer drawn uniformly from ``lo ... hi`` (both included, ``hi - lo >= 1``)."""
    first = lo | 1
    return first + 2 * int(rng.integers(0, (hi - first) // 2 + 1))


def _outline(rng: np.random.Generator) -> np.ndarray:
    """The inside mask ``(H, W) bool`` of a rectilinear outline.

    ``H`` and ``W`` are odd, so the exterior wall around it (``H + 6`` by
    ``W + 6`` pixels) is odd too and centres exactly on pixel 128, as RPLAN's
    plans do: min + max = 256 in rows and columns, every wall on a whole pixel.
    """
    W = _odd(rng, 110, 225)
    H = _odd(rng, max(95, int(W * 0.55)), min(226, int(W * 1.3)))
    m = np.ones((H, W), dtype=bool)
    kind = OUTLINE_KINDS[rng.choice(len(OUTLINE_KINDS), p=_KIND_P)]

    def notch(corner: int, fa=(0.2, 0.45), fb=(0.2, 0.45)) -> tuple[int, int]:
        a = max(18, int(W * rng.uniform(*fa)))
        b = max(18, int(H * rng.uniform(*fb)))
        r = slice(0, b) if corner in (0, 1) else slice(H - b, H)
        c = slice(0, a) if corner in (0, 3) else slice(W - a, W)
        m[r, c] = False
        return a, b

    if kind == "L":
        notch(int(rng.integers(4)))
    elif kind == "T":
        side = int(rng.integers(2))  # notch both corners of the top or the bottom
        notch(0 if side == 0 else 3, (0.15, 0.32))
        notch(1 if side == 0 else 2, (0.15, 0.32))
    elif kind == "U":
        a = int(W * rng.uniform(0.22, 0.4))
        b = int(H * rng.uniform(0.2, 0.4))
        c0 = int(rng.integers(int(W * 0.3), W - int(W * 0.3) - a + 1)) if W - int(W * 0.6) - a > 0 else (W - a) // 2
        rows = slice(0, b) if rng.random() < 0.5 else slice(H - b, H)
        m[rows, c0 : c0 + a] = False
    elif kind == "notched":
        for corner in rng.choice(4, size=int(rng.integers(2, 4)), replace=False):
            notch(int(corner), (0.1, 0.25), (0.1, 0.25))
        if rng.random() < 0.5:  # a small notch in the middle of a side
            a, b = int(rng.integers(18, 40)), int(rng.integers(6, 14))
            c0 = int(rng.integers(W // 3, max(W // 3 + 1, 2 * W // 3 - a)))
            m[H - b :, c0 : c0 + a] = False
    elif kind == "stepped":
        corner = int(rng.integers(4))
        a1, b1 = notch(corner, (0.3, 0.45), (0.12, 0.22))
        a2 = max(18, int(a1 * rng.uniform(0.35, 0.65)))
        b2 = b1 + max(18, int(H * rng.uniform(0.12, 0.22)))
        r = slice(0, b2) if corner in (0, 1) else slice(H - b2, H)
        c = slice(0, a2) if corner in (0, 3) else slice(W - a2, W)
        m[r, c] = False
    # every arm must stay at least 30 px wide and the outline one piece
    if ndimage.label(m)[1] != 1 or np.any(_opened(m, 31) != m):
        raise _Retry
    return m


# --------------------------------------------------------------------------- rooms


def _split(inside: np.ndarray, n_target: int, rng: np.random.Generator) -> np.ndarray:
    """Rooms by recursive splitting: labels ``(H, W) int`` (0 = wall)."""
    regions = [inside.copy()]
    stuck: set[int] = set()
    while len(regions) < n_target:
        order = [i for i in np.argsort([-r.sum() for r in regions]) if i not in stuck]
        if not order:
            break
        i = int(order[0])
        reg = regions[i]
        rows, cols = np.flatnonzero(reg.any(1)), np.flatnonzero(reg.any(0))
        h, w = rows[-1] - rows[0] + 1, cols[-1] - cols[0] + 1
        for _ in range(12):
            axis = 0 if (h > w) ^ (rng.random() < 0.15) else 1  # cut across the longer side
            lo, span = (rows[0], h) if axis == 0 else (cols[0], w)
            pos = lo + int(span * rng.uniform(0.28, 0.72))
            band = np.zeros_like(reg)
            if axis == 0:
                band[pos : pos + WALL, :] = True
            else:
                band[:, pos : pos + WALL] = True
            if not _clean_cut(reg, axis, pos):
                continue
            lab, n = ndimage.label(reg & ~band)
            pieces = [lab == k for k in range(1, n + 1)]
            ok = n >= 2 and all(_fits(p) for p in pieces)
            if ok:
                regions[i : i + 1] = pieces
                stuck.clear()
                break
        else:
            stuck.add(i)
    labels = np.zeros(inside.shape, dtype=np.int32)
    for k, r in enumerate(regions, 1):
        labels[r] = k
    return labels


def _clean_cut(reg: np.ndarray, axis: int, pos: int) -> bool:
    """A cut at ``pos`` makes a 3-px wall only if the region lies on both of its
    sides wherever it crosses the band (else the wall would thicken the exterior)."""
    r = reg if axis == 0 else reg.T
    if pos < 1 or pos + WALL >= r.shape[0]:
        return False
    cross = r[pos : pos + WALL]
    line = cross[0]
    return bool(np.all(cross == line) and np.array_equal(line, line & r[pos - 1] & r[pos + WALL]))


def _fits(piece: np.ndarray) -> bool:
    if piece.sum() < _MIN_AREA:
        return False
    # every part of a room at least _MIN_SIDE wide: no slivers. The opening of a mask lies inside it and reads
    # nothing beyond its bounding box (the filters' border is 0, as the pixels outside are): the box alone
    rows, cols = np.flatnonzero(piece.any(1)), np.flatnonzero(piece.any(0))
    box = piece[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    return bool(np.array_equal(_opened(box, _MIN_SIDE), box))


def _nearest(labels: np.ndarray, axis: int, step: int) -> np.ndarray:
    """For each pixel, the first room label within WALL + 1 pixels in one direction (0 if none)."""
    out = np.zeros_like(labels)
    n = labels.shape[axis]
    for k in range(WALL + 1, 0, -1):  # nearest last, so it wins
        src = [slice(None)] * 2
        dst = [slice(None)] * 2
        if step > 0:
            src[axis], dst[axis] = slice(k, n), slice(0, n - k)
        else:
            src[axis], dst[axis] = slice(0, n - k), slice(k, n)
        shifted = np.zeros_like(labels)
        shifted[tuple(dst)] = labels[tuple(src)]
        out = np.where(shifted > 0, shifted, out)
    return out


def _between(labels: np.ndarray, wall: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per axis, the room labels on either side of each wall pixel (axis 1: left/right)."""
    out = []
    for axis in (0, 1):
        a, b = _nearest(labels, axis, -1), _nearest(labels, axis, +1)
        out.append((np.where(wall, a, 0), np.where(wall, b, 0)))
    return out


def _pair_mask(sides, axis: int, p: int, q: int) -> np.ndarray:
    a, b = sides[axis]
    return ((a == p) & (b == q)) | ((a == q) & (b == p))


def _door_runs(mask: np.ndarray, axis: int, length: int) -> list[tuple[int, int]]:
    """Runs along a wall where the wall is crossed at full thickness, long enough for a door.

    ``axis`` is the axis across the wall (0: the wall is horizontal).
    Returns (start, stop) index runs along the wall.
    """
    full = mask.sum(axis=axis) == WALL
    runs, start = [], None
    for i, f in enumerate(np.append(full, False)):
        if f and start is None:
            start = i
        elif not f and start is not None:
            if i - start >= length + 4:
                runs.append((start, i))
            start = None
    return runs


def _door_pixels(mask: np.ndarray, axis: int, run: tuple[int, int], length: int, rng) -> np.ndarray:
    s0 = int(rng.integers(run[0] + 2, run[1] - length - 2 + 1))
    door = np.zeros_like(mask)
    if axis == 0:
        door[:, s0 : s0 + length] = mask[:, s0 : s0 + length]
    else:
        door[s0 : s0 + length, :] = mask[s0 : s0 + length, :]
    return door


def _merge_living(labels: np.ndarray, inside: np.ndarray, rng) -> int:
    """Merge the largest room with a neighbour (and the wall between); returns its label."""
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    big = int(np.argmax(sizes))
    if rng.random() < 0.15:
        return big
    wall = inside & (labels == 0)
    sides = _between(labels, wall)
    cands = []
    for q in range(1, len(sizes)):
        if q == big:
            continue
        for axis in (0, 1):
            m = _pair_mask(sides, axis, big, q)
            if m.sum() >= WALL * 12:
                cands.append((q, axis, m))
    if not cands:
        return big
    q, axis, m = cands[int(rng.integers(len(cands)))]
    merged = (labels == big) | (labels == q) | m
    if not _fits(merged):
        return big
    labels[merged] = big
    return big


# --------------------------------------------------------------------------- the plan


def _assign_types(labels: np.ndarray, living: int, inside: np.ndarray, rng) -> dict[int, int]:
    ids = [i for i in np.unique(labels) if i > 0 and i != living]
    sizes = {i: int((labels == i).sum()) for i in ids}
    ids.sort(key=lambda i: -sizes[i])
    types = {living: LIVING_ROOM}
    rest = list(ids)
    if rest:
        types[rest.pop(0)] = MASTER_ROOM
    n_bath = 1 if len(ids) < 5 else int(rng.integers(1, 3))
    for _ in range(min(n_bath, len(rest))):
        types[rest.pop()] = BATHROOM
    if rest:
        k = rest.pop(len(rest) - 1 - int(rng.integers(min(2, len(rest)))))
        types[k] = KITCHEN
    outer = ndimage.binary_dilation(~inside, iterations=1)
    for i in rest:
        room = labels == i
        rows, cols = np.flatnonzero(room.any(1)), np.flatnonzero(room.any(0))
        thin = min(rows[-1] - rows[0], cols[-1] - cols[0]) + 1 <= 32
        if thin and (room & outer).any() and rng.random() < 0.45:
            types[i] = BALCONY
        elif sizes[i] < 1600 and rng.random() < 0.3:
            types[i] = STORAGE if rng.random() < 0.6 else ENTRANCE  # small rooms only
        else:
            types[i] = int(rng.choice(_OTHER_TYPES, p=_OTHER_P))
    return types


def _front_door(room: np.ndarray, inside: np.ndarray, rng) -> np.ndarray | None:
    """Exterior-wall pixels of a 3 x 13-15 front door onto ``room`` (local grid, padded)."""
    width = int(rng.integers(13, 16))
    options = []
    for axis, step in ((0, -1), (0, 1), (1, -1), (1, 1)):
        outside_next = ~np.roll(inside, -step, axis=axis)  # the neighbour in that direction is outside
        edge = room & outside_next
        lines = edge.any(axis=1 - axis)
        for idx in np.flatnonzero(lines):
            run = edge[idx, :] if axis == 0 else edge[:, idx]
            runs = _door_runs(run[None, :].repeat(WALL, 0), 0, width + 4)
            options += [(axis, step, int(idx), r) for r in runs]
    if not options:
        return None
    axis, step, idx, (a, b) = options[int(rng.integers(len(options)))]
    s0 = int(rng.integers(a + 4, b - width - 4 + 1))
    door = np.zeros_like(inside)
    rng_rows = range(idx + step, idx + step * (WALL + 1), step)
    for r in rng_rows:
        if axis == 0:
            door[r, s0 : s0 + width] = True
        else:
            door[s0 : s0 + width, r] = True
    return door


def generate_plan(rng: np.random.Generator, max_tries: int = 200) -> np.ndarray:
    """One synthetic plan.

    Parameters
    ----------
    rng : numpy.random.Generator

    Returns
    -------
    (256, 256, 4) uint8
        Channels boundary, category, instance, inside, as RPLAN stores them.
    """
    for _ in range(max_tries):
        try:
            return _try_plan(rng)
        except _Retry:
            continue
    raise GeometryError("could not draw a plan that meets the constraints")  # pragma: no cover


def _try_plan(rng: np.random.Generator) -> np.ndarray:
    core = _outline(rng)
    H, W = core.shape
    pad = WALL + 1
    inside = np.zeros((H + 2 * pad, W + 2 * pad), dtype=bool)
    inside[pad : pad + H, pad : pad + W] = core
    n_target = int(rng.integers(5, 12))
    labels = _split(inside, n_target, rng)
    living = _merge_living(labels, inside, rng)
    ids = [int(i) for i in np.unique(labels) if i > 0]
    if not 4 <= len(ids) <= 10:
        raise _Retry
    types = _assign_types(labels, living, inside, rng)

    # interior doors along a spanning tree from the living room
    wall = inside & (labels == 0)
    sides = _between(labels, wall)
    doors = np.zeros_like(inside)
    reached, frontier = {living}, [living]
    while frontier:
        p = frontier.pop(0)
        for q in ids:
            if q in reached:
                continue
            length = int(rng.integers(9, 13))
            opts = []
            for axis in (0, 1):
                m = _pair_mask(sides, axis, p, q)
                if m.any():
                    opts += [(axis, m, r) for r in _door_runs(m, axis, length)]
            if opts:
                axis, m, run = opts[int(rng.integers(len(opts)))]
                doors |= _door_pixels(m, axis, run, length, rng)
                reached.add(q)
                frontier.append(q)
    if len(reached) != len(ids):
        raise _Retry
    front = _front_door(labels == living, inside, rng)
    if front is None:
        raise _Retry

    ring = ndimage.binary_dilation(inside, np.ones((3, 3), bool), iterations=WALL) & ~inside
    # instance ids in raster order of each room's first pixel
    firsts = sorted(ids, key=lambda i: int(np.argmax((labels == i).ravel())))
    instance = np.zeros(inside.shape, dtype=np.uint8)
    category = np.full(inside.shape, EXTERNAL_AREA, dtype=np.uint8)
    for k, i in enumerate(firsts, 1):
        instance[labels == i] = k
        category[labels == i] = types[i]
    category[wall] = INTERIOR_WALL
    category[doors] = INTERIOR_DOOR
    category[ring] = EXTERIOR_WALL
    category[front] = FRONT_DOOR
    boundary = np.zeros(inside.shape, dtype=np.uint8)
    boundary[ring] = BOUNDARY_EXTERIOR_WALL
    boundary[front] = BOUNDARY_FRONT_DOOR

    local = np.stack([boundary, category, instance, np.where(inside, INSIDE, 0).astype(np.uint8)], axis=-1)
    # centre the bounding box of the boundary channel exactly at (128, 128), as
    # RPLAN does: its sides are odd (the outline's are), so min + max = 256
    rows, cols = np.flatnonzero(boundary.any(1)), np.flatnonzero(boundary.any(0))
    local = local[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    h, w = local.shape[:2]
    if max(h, w) > PLAN_SIZE - 20 or h % 2 == 0 or w % 2 == 0:
        raise _Retry
    r0, c0 = 128 - (h - 1) // 2, 128 - (w - 1) // 2
    out = np.zeros((PLAN_SIZE, PLAN_SIZE, 4), dtype=np.uint8)
    out[..., 1] = EXTERNAL_AREA
    out[r0 : r0 + h, c0 : c0 + w] = local
    return out


# --------------------------------------------------------------------------- batch


def synth_plans(n: int, out: str | Path, seed: int = 0, defects: bool = False, progress: bool = True) -> list[Path]:
    """Write ``0.png`` ... ``n-1.png`` into ``out``.

    Plan ``i`` is drawn from ``default_rng([seed, i])`` (defects from
    ``default_rng([seed, i, 1])``): the same seed gives the same bytes, and a
    plan does not depend on how many others are drawn.
    """
    from tqdm import tqdm

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in tqdm(range(n), desc="synth-plans", unit="plan", disable=not progress or n < 50):
        plan = generate_plan(np.random.default_rng([seed, i]))
        if defects:
            plan, _ = add_defects(plan, np.random.default_rng([seed, i, 1]))
        path = out / f"{i}.png"
        atomic_write_bytes(path, encode_png(plan))
        paths.append(path)
    return paths
