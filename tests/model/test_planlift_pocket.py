"""Rooms begun in a small pocket (housewire_model.planlift.pocket): the moves kept are exactly those from which
some way to close rings enough pixels and no island, against a brute-force search over pixel paths."""

import numpy as np

from housewire_model.planlift.enclosure import crossings, island_rays
from housewire_model.planlift.grammar import _run
from housewire_model.planlift.pocket import pocket_moves, ring_pixel_count


def test_ring_pixel_count_by_hand():
    assert ring_pixel_count([(0, 0), (3, 0), (3, 3), (0, 3)]) == 16  # a 4 x 4 block
    assert ring_pixel_count([(0, 0), (1, 0), (1, 1), (0, 1)]) == 4
    # an L: rows 0-1 of columns 0-4, and rows 2-3 of columns 0-2
    assert ring_pixel_count([(0, 0), (4, 0), (4, 1), (2, 1), (2, 3), (0, 3)]) == 10 + 6


def _corners_of(loop):
    """The corners ``(col, row)`` of a closed 4-connected pixel loop ``[(row, col), ...]``."""
    out = []
    for i in range(len(loop)):
        a, b, c = loop[i - 1], loop[i], loop[(i + 1) % len(loop)]
        if (b[0] - a[0], b[1] - a[1]) != (c[0] - b[0], c[1] - b[1]):
            out.append((b[1], b[0]))
    return out


def _oracle(walk, rays, corners, r0, c0, moves, along_row, need):
    """Per move, a depth-first search over every self-avoiding pixel path from the new corner (its first step
    off the side just drawn) to the pixel below the first corner; it closes where the whole loop rings ``need``
    pixels or more and crosses every ray an even number of times (a path straight up the first corner's
    column from a corner drawn in it closes nothing)."""
    H, W = walk.shape
    c, r = corners[-1]
    drawn = []
    for (xa, ya), (xb, yb) in zip(corners[:-1], corners[1:]):
        n = max(abs(xb - xa), abs(yb - ya))
        drawn += [(ya + (yb - ya) * t // n, xa + (xb - xa) * t // n) for t in range(n)]
    target = (r0 + 1, c0)
    out = []
    for v in moves:
        rest = walk.copy()
        if along_row:
            rest[r, min(c, v):max(c, v) + 1] = False
            start, side = (r, v), [(r, u) for u in range(c, v, 1 if v > c else -1)]
        else:
            rest[min(r, v):max(r, v) + 1, c] = False
            start, side = (v, c), [(u, c) for u in range(r, v, 1 if v > r else -1)]
        base = drawn + side
        used = np.zeros_like(rest)

        def search(path):
            y, x = path[-1]
            if (y, x) == target:
                if start[1] == c0 and all(p[1] == c0 for p in path):
                    return False
                loop = base + path
                bits = crossings(rays, [(p[1], p[0]) for p in loop + loop[:1]]) if len(rays) else 0
                return bits == 0 and ring_pixel_count(_corners_of(loop)) >= need
            steps = ((-1, 0), (1, 0), (0, -1), (0, 1))
            if len(path) == 1:
                steps = steps[:2] if along_row else steps[2:]
            for dy, dx in steps:
                ny, nx = y + dy, x + dx
                if 0 <= ny < H and 0 <= nx < W and rest[ny, nx] and not used[ny, nx]:
                    used[ny, nx] = True
                    found = search(path + [(ny, nx)])
                    used[ny, nx] = False
                    if found:
                        return True
            return False

        out.append(search([start]))
    return np.array(out)


def _case(rng):
    """A room's outline begun on a small random grid (first corner in row 1, 1 to 3 sides drawn as the grammar
    walks them), or None."""
    H, W = (int(v) for v in rng.integers(5, 9, 2))
    free = np.zeros((H, W), bool)
    free[1:-1, 1:-1] = rng.random((H - 2, W - 2)) < 0.88
    xs = np.flatnonzero(free[1])
    if not len(xs):
        return None
    r0 = r = 1
    c0 = c = int(rng.choice(xs))
    walkable = free.copy()
    walkable[:r0] = False
    walkable[r0, :c0 + 1] = False
    rays = island_rays(walkable)
    visited = np.zeros((H, W), bool)
    visited[r0, c0] = True
    corners, bits = [(c0, r0)], 0
    k = int(rng.integers(1, 4))
    for i in range(k):
        fv = walkable & ~visited
        lo, hi = _run(fv[r], c) if i % 2 == 0 else _run(fv[:, c], r)
        opts = [u for u in range(lo, hi + 1) if u != (c if i % 2 == 0 else r) and (i or u > c)]
        if not opts:
            return None
        v = int(rng.choice(opts))
        if i % 2 == 0:
            visited[r, min(c, v):max(c, v) + 1] = True
            bits ^= crossings(rays, [(c, r), (v, r)])
            c = v
        else:
            visited[min(r, v):max(r, v) + 1, c] = True
            r = v
        corners.append((c, r))
    walk = walkable & ~visited
    along_row = k % 2 == 0
    lo, hi = _run(walk[r], c) if along_row else _run(walk[:, c], r)
    moves = np.array([u for u in range(lo, hi + 1) if u != (c if along_row else r)], np.int64)
    return (walk, rays, bits, corners, r0, c0, moves, along_row) if len(moves) else None


def test_pocket_moves_match_a_brute_force_search():
    """On random small grids (some with islands), the moves kept are exactly those the brute force closes big
    enough; some are refused for their size alone (a way back exists, round too few pixels)."""
    rng = np.random.default_rng(0)
    checked = kept = small = 0
    while checked < 150:
        case = _case(rng)
        if case is None:
            continue
        walk, rays, bits, corners, r0, c0, moves, along_row = case
        need = int(rng.integers(4, 20))
        exhaustive = dict(pocket=10**6, budget=10**9)
        got = pocket_moves(walk, rays, bits, corners, r0, c0, moves, along_row, need, **exhaustive)
        want = _oracle(walk, rays, corners, r0, c0, moves, along_row, need)
        assert (got == want).all(), (walk.astype(int), rays, corners, moves, along_row, need, got, want)
        any_ring = pocket_moves(walk, rays, bits, corners, r0, c0, moves, along_row, 1, **exhaustive)
        assert not (got & ~any_ring).any()
        checked += 1
        kept += int(got.sum())
        small += int((any_ring & ~got).sum())
    assert kept > 100 and small > 50


def test_a_search_past_its_budget_or_in_a_wide_space_keeps_the_move():
    """The rule refuses only what it has proven: a search cut by its budget, or not run because the free
    space is wider than the pocket, keeps every move."""
    rng = np.random.default_rng(1)
    refused = 0
    while refused < 20:
        case = _case(rng)
        if case is None:
            continue
        walk, rays, bits, corners, r0, c0, moves, along_row = case
        full = pocket_moves(walk, rays, bits, corners, r0, c0, moves, along_row, 12, pocket=10**6, budget=10**9)
        if full.all():
            continue
        refused += int((~full).sum())
        assert pocket_moves(walk, rays, bits, corners, r0, c0, moves, along_row, 12, pocket=10**6, budget=0).all()
        assert pocket_moves(walk, rays, bits, corners, r0, c0, moves, along_row, 12, pocket=1, budget=10**9).all()
