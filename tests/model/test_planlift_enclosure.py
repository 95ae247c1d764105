"""Rings round no earlier room (housewire_model.planlift.enclosure): the islands' rays, the parity of a path
against them, and the moves that keep a way to close round no island, against a brute-force search."""

from collections import deque

import numpy as np

from housewire_model.planlift.enclosure import crossings, island_rays, parity_moves, ray_prefix
from housewire_model.planlift.grammar import _run, line_moves, tokens_to_close


def test_island_rays_by_hand():
    walkable = np.ones((8, 9), bool)
    walkable[0, :] = False  # a blocked border row: joined to the side, no island
    walkable[3:5, 4:6] = False  # an island: its top-left pixel (3, 4)
    walkable[6, 1] = walkable[7, 0] = False  # joined to the side diagonally (8-connected): no island
    walkable[6, 7] = False  # a one-pixel island
    assert island_rays(walkable).tolist() == [[3, 4], [6, 7]]
    assert island_rays(np.ones((5, 5), bool)).shape == (0, 2)


def test_crossings_by_hand():
    rays = np.array([[3, 4], [6, 7]])
    # a row side at row 1 from column 2 to 6 crosses ray 0 (between columns 4 and 5, rows above 3) and not ray 1
    # (between 7 and 8); one at row 5 from 8 back to 2 crosses ray 1 only (ray 0 ends above row 3)
    assert crossings(rays, [(2, 1), (6, 1)]) == 0b01
    assert crossings(rays, [(2, 1), (6, 1), (6, 5), (8, 5)]) == 0b11
    assert crossings(rays, [(2, 1), (6, 1), (6, 5), (8, 5), (2, 5)]) == 0b01  # ray 1 crossed back
    assert crossings(rays, [(2, 1), (4, 1)]) == 0  # ends on column 4: not across
    assert crossings(rays, [(5, 1), (4, 1)]) == 0b01  # either way
    # a closed ring round the island crosses its ray once; one beside it, zero or twice
    assert crossings(rays, [(3, 2), (6, 2), (6, 5), (3, 5), (3, 2)]) == 0b01
    assert crossings(rays, [(0, 2), (3, 2), (3, 6), (0, 6), (0, 2)]) == 0


def _cross(rays, y, a, b):
    a, b = sorted((a, b))
    return sum(1 << j for j, (ry, rx) in enumerate(rays) if y < ry and a <= rx < b)


def _oracle(avail, rays, bits, r, c, lo, hi, along_row, target):
    """parity_moves by brute force: per move, a breadth-first search over (pixel, parity bits) on the grid
    without the side just drawn."""
    H, W = avail.shape
    out = np.zeros(hi - lo + 1, bool)
    for x in range(lo, hi + 1):
        if x == (c if along_row else r):
            continue
        rest = avail.copy()
        if along_row:
            rest[r, min(c, x):max(c, x) + 1] = False
            (y0, z0), b0 = (r, x), bits ^ _cross(rays, r, c, x)
        else:
            rest[min(r, x):max(r, x) + 1, c] = False
            (y0, z0), b0 = (x, c), bits
        todo = deque()
        for dy, dz in ((-1, 0), (1, 0)) if along_row else ((0, -1), (0, 1)):
            if 0 <= y0 + dy < H and 0 <= z0 + dz < W and rest[y0 + dy, z0 + dz]:
                todo.append((y0 + dy, z0 + dz, b0 ^ _cross(rays, y0, z0, z0 + dz)))
        seen = set()
        while todo:
            state = todo.popleft()
            if state in seen:
                continue
            seen.add(state)
            y, z, b = state
            if (y, z) == target and b == 0:
                out[x - lo] = True
                break
            for dy, dz in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                if 0 <= y + dy < H and 0 <= z + dz < W and rest[y + dy, z + dz]:
                    todo.append((y + dy, z + dz, b ^ _cross(rays, y, z, z + dz)))
    return out


def test_parity_moves_match_a_brute_force_search():
    """On random grids with islands, pens, parities and targets, the moves kept are exactly those from which a
    path reaches the target holding no parity bit; and some moves line_moves keeps (a way back exists) are
    refused, because every way back closes round an island."""
    rng = np.random.default_rng(0)
    checked = kept = refused = 0
    for _ in range(1200):
        H, W = (int(v) for v in rng.integers(6, 12, 2))
        avail = np.zeros((H, W), bool)
        avail[1:-1, 1:-1] = rng.random((H - 2, W - 2)) < rng.uniform(0.7, 0.95)
        r, c = int(rng.integers(1, H - 1)), int(rng.integers(1, W - 1))
        walkable = avail.copy()
        walkable[r, c] = True
        avail[r, c] = False
        along = bool(rng.integers(2))
        lo, hi = _run(avail[r], c) if along else _run(avail[:, c], r)
        if along and c < hi and rng.random() < 0.3:
            lo = c + 1  # an outline's first side: the pen just before its stretch
        rays = island_rays(walkable)
        if lo == hi or not len(rays):
            continue
        free = np.argwhere(avail)
        target = tuple(int(v) for v in free[rng.integers(len(free))])
        on_line = (target[0] == r and lo <= target[1] <= hi) if along else (target[1] == c and lo <= target[0] <= hi)
        if on_line:
            continue  # line_moves' case, kept by parity_moves
        bits = int(rng.integers(1 << len(rays)))
        got = parity_moves(avail, rays, bits, r, c, lo, hi, along, target)
        want = _oracle(avail, rays, bits, r, c, lo, hi, along, target)
        judged = np.ones(len(got), bool)
        if along and lo <= target[1] <= hi:
            judged[target[1] - lo] = False  # line_moves' exception, kept by parity_moves
            assert got[target[1] - lo] or target[1] == c
        assert (got[judged] == want[judged]).all(), (avail.astype(int), r, c, lo, hi, target, along, rays, bits)
        if along:
            ways = line_moves(avail, r, c, lo, hi, target)
        else:
            ways = line_moves(avail.T, c, r, lo, hi, target[::-1], False)
        assert not (want & ~ways)[judged].any()  # parity only ever refuses more
        checked += 1
        kept += int(want[judged].sum())
        refused += int((ways & ~want)[judged].sum())
    assert checked > 450 and kept > 1200 and refused > 200


def _oracle_tokens(avail, r0, c0, depth, rays):
    """tokens_to_close with rays by fixed-point iteration over (parity, pixel): a pen closes holding the bits
    its closing side takes back to none; one token moves it anywhere on its row's run (its bits changed by
    the rays crossed) or its column's run, the two in turn."""
    H, W = avail.shape
    B, far = 1 << len(rays), depth + 1
    pref = ray_prefix(rays, (H, W))
    across, down = np.full((B, H, W), far), np.full((B, H, W), far)
    for y in range(r0 + 1, H):
        for x in range(W):
            a, b = sorted((x, c0))
            if avail[y, x] and x != c0 and avail[y, a:b + 1].all() and avail[r0 + 1:y + 1, c0].all():
                across[pref[y, x] ^ pref[y, c0], y, x] = 0
    for _ in range(depth + 1):
        for b in range(B):
            for y, x in np.argwhere(avail):
                lo, hi = _run(avail[y], x)
                best = 1 + min(down[b ^ pref[y, x] ^ pref[y, q], y, q] for q in range(lo, hi + 1))
                across[b, y, x] = min(across[b, y, x], best if best <= depth else far)
                lo, hi = _run(avail[:, x], y)
                best = 1 + min(across[b, q, x] for q in range(lo, hi + 1))
                down[b, y, x] = min(down[b, y, x], best if best <= depth else far)
    return across, down


def test_tokens_to_close_per_parity_matches_a_fixed_point():
    """The corner budget per parity: equal to a fixed-point count on random grids with islands, the plain
    count's where the rays are none, and never below it (a closing round an island is no closing)."""
    rng = np.random.default_rng(0)
    checked = differs = 0
    for _ in range(120):
        H, W = (int(v) for v in rng.integers(6, 10, 2))
        avail = np.zeros((H, W), bool)
        avail[1:-1, 1:-1] = rng.random((H - 2, W - 2)) < 0.85
        rays = island_rays(avail)
        if not 0 < len(rays) <= 3:
            continue
        free = np.argwhere(avail[1:-1]) + (1, 0)
        r0, c0 = (int(v) for v in free[rng.integers(len(free))])
        depth = int(rng.integers(2, 8))
        across, down = tokens_to_close(avail, r0 - 1, c0, depth, rays)
        want = _oracle_tokens(avail, r0 - 1, c0, depth, rays)
        assert (across == want[0]).all() and (down == want[1]).all(), (avail.astype(int), r0 - 1, c0, rays)
        plain = tokens_to_close(avail, r0 - 1, c0, depth)
        none = tokens_to_close(avail, r0 - 1, c0, depth, rays[:0])
        assert (none[0][0] == plain[0]).all() and (none[1][0] == plain[1]).all()
        assert (across >= plain[0][None]).all() and (down >= plain[1][None]).all()
        checked += 1
        differs += int((across[0] > plain[0]).any())
    assert checked >= 50 and differs >= 10
