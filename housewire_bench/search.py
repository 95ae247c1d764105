"""Nearest neighbours under an expensive distance, pruned by lower bounds.

For each shape of the union (references then samples) we need its nearest
reference and its nearest sample. Candidates are visited in increasing order
of a lower bound; the search stops as soon as the next bound exceeds the best
exact distance found (ties go to the lowest index, as the metrics require), so
the result is identical to the minimum over the full matrix.

Optional refinement levels (tighter, costlier lower bounds) sit between the
cheap bound and the exact distance: a candidate is refined level by level,
each time only if its current bound still lets it win.

Exact distances and refinements are requested in rounds: each unfinished
search names the one pair it needs next, the round's pairs are computed together (in parallel,
and each pair once, since the distances are symmetric), and the searches go
on. A search never needs a pair whose bound says it cannot win.
"""

from __future__ import annotations

import heapq
from typing import Callable, Sequence

import numpy as np

from .setmetrics import Neighbours

__all__ = ["pruned_neighbours", "full_neighbours", "pruned_knn"]

#: Tie indices of a ``below`` search's virtual entry: -1 lets a candidate at the
#: threshold lose (strictly below wanted), a huge index lets it win (at or below).
_VIRTUAL = (-1, 1 << 62)


class _Search:
    """The ``k`` nearest candidates of ``u`` (ties toward the lowest index).

    Every candidate starts with its level-0 bound (sorted once); a refinement
    level ``r`` (1 .. R) replaces a candidate's bound by a tighter one, and
    level ``R + 1`` is the exact distance. Candidates are always taken in
    order of their current bound, so a pair is refined only while it could
    still win.
    """

    __slots__ = ("u", "order", "lb", "pos", "heap", "found", "k", "first")

    def __init__(self, u: int, cands: np.ndarray, lb: np.ndarray, k: int = 1,
                 below: tuple[float, int] | None = None):
        self.u, self.k = u, k
        o = np.lexsort((cands, lb))  # by bound, then by index
        self.order, self.lb = cands[o], lb[o]
        self.pos = 0
        self.heap: list[tuple[float, int, int]] = []  # refined candidates: (bound, index, level)
        self.found: list[tuple[float, int]] = []  # the best (distance, index) pairs, sorted
        # ``below = (t, tie)``: only whether some candidate comes before (t, tie) matters;
        # a virtual entry makes the usual pruning do exactly that, and the search
        # stops at the first real one
        self.first = below is not None
        if below is not None:
            self.found.append(below)

    @property
    def exists(self) -> bool:
        """For a ``below`` search: a candidate comes before the threshold."""
        return bool(self.found) and self.found[0][1] not in _VIRTUAL

    @property
    def best(self) -> float:
        return self.found[0][0] if self.found else np.inf

    @property
    def best_j(self) -> int:
        return self.found[0][1] if self.found else -1

    def step(self, memo: dict, refined: list[dict]) -> tuple[int, tuple[int, int]] | None:
        """Advance with what is known; return ``(level, pair)`` needed next, or None when done.

        ``memo`` holds exact distances, ``refined[r - 1]`` the level-``r`` bounds.
        """
        while True:
            if self.pos < len(self.order):
                top = (float(self.lb[self.pos]), int(self.order[self.pos]), 0)
                from_heap = bool(self.heap) and self.heap[0] < top
                if from_heap:
                    top = self.heap[0]
            elif self.heap:
                top, from_heap = self.heap[0], True
            else:
                return None
            lb, j, level = top
            # taken by (bound, index): once a bound passes the k-th best, nothing later can enter
            if len(self.found) == self.k and (lb, j) > self.found[-1]:
                return None
            if self.first and self.exists:
                return None
            key = (self.u, j) if self.u < j else (j, self.u)
            d = memo.get(key)
            if d is None and level < len(refined):
                b = refined[level].get(key)
                if b is None:
                    return level + 1, key
                self._pop(from_heap)
                heapq.heappush(self.heap, (max(lb, b), j, level + 1))
                continue
            if d is None:
                return len(refined) + 1, key
            self._pop(from_heap)
            self.found.append((d, j))
            self.found.sort()
            del self.found[self.k :]

    def ahead(self, memo: dict, refined: list[dict], m: int) -> list[tuple[int, tuple[int, int]]]:
        """Up to ``m`` further requests after the one :meth:`step` returned: the next
        candidates still in the race, in bound order (work a later round would
        likely ask for, done now so that a round with few searches left still
        keeps every worker busy)."""
        if m <= 0 or (self.first and self.exists):
            return []
        nxt = sorted(self.heap)[: m + 1]
        stop = min(len(self.order), self.pos + m + 1)
        nxt += [(float(b), int(j), 0) for b, j in zip(self.lb[self.pos : stop], self.order[self.pos : stop])]
        nxt.sort()
        out = []
        for lb, j, level in nxt[1:]:
            if len(self.found) == self.k and (lb, j) > self.found[-1]:
                break
            key = (self.u, j) if self.u < j else (j, self.u)
            if key in memo:
                continue
            if level < len(refined):
                if key in refined[level]:
                    continue
                out.append((level + 1, key))
            else:
                out.append((len(refined) + 1, key))
            if len(out) == m:
                break
        return out

    def _pop(self, from_heap: bool) -> None:
        if from_heap:
            heapq.heappop(self.heap)
        else:
            self.pos += 1


def pruned_neighbours(
    n_ref: int,
    n_gen: int,
    lower_bound_row: Callable[[int], np.ndarray],
    exact: Callable[[list[tuple[int, int]]], list[float]],
    memo: dict | None = None,
    progress: bool = False,
    desc: str = "pairs",
    refine: Sequence[Callable[[list[tuple[int, int]]], list[float]]] = (),
    min_round: int = 8,
    batch: Callable[[dict], dict] | None = None,
) -> tuple[Neighbours, dict]:
    """What COV, MMD and 1-NN need, exactly: every reference's nearest sample
    (distance), every sample's nearest reference (distance and index), and
    whether each shape's nearest other shape is of its own set.

    Parameters
    ----------
    n_ref, n_gen : int
        The union is ``range(n_ref + n_gen)``, references first.
    lower_bound_row : callable
        ``u -> (n_ref + n_gen,) float`` lower bounds on ``D(u, v)`` for every v.
    exact : callable
        A list of pairs ``(u, v)``, ``u < v``, to their exact distances.
    memo : dict, optional
        Known exact distances by pair (from a cache); filled in place.
    refine : sequence of callable, optional
        Tighter and costlier lower bounds, in order: each maps a list of pairs
        to bounds on their distances. A candidate climbs them one by one, and
        reaches the exact distance only if every bound leaves it in the race.
    min_round : int
        Requests per round below which searches ask ahead (keep it above the
        number of workers behind ``exact``).
    batch : callable, optional
        A whole round at once: ``{level: pairs}`` to ``{level: values}``, levels
        1 .. ``len(refine)`` the refinements and ``len(refine) + 1`` the exact
        distance (see :func:`_run`); it replaces the calls to ``refine`` and ``exact``.

    Returns
    -------
    Neighbours, and the memo of every exact distance computed or reused.
    """
    from tqdm import tqdm

    n = n_ref + n_gen
    memo = {} if memo is None else memo
    refined: list[dict] = [{} for _ in refine]
    refs, gens = np.arange(n_ref), np.arange(n_ref, n)
    rows = [lower_bound_row(u) for u in tqdm(range(n), desc=f"{desc}: bounds", unit="shape", disable=not progress)]
    # 1: every reference's nearest sample (MMD) and every sample's nearest reference (COV)
    other = [_Search(u, gens if u < n_ref else refs, rows[u][gens if u < n_ref else refs]) for u in range(n)]
    _run(other, exact, memo, progress, desc, refine, refined, min_round, batch)
    d_other = np.array([s.best for s in other])
    i_other = np.array([s.best_j for s in other], dtype=np.int64)
    # 2 (1-NN): is a shape of its own set nearer than that? A reference ties toward
    # itself (references come first in the union), a sample needs a strictly nearer sample.
    same = []
    for u in range(n):
        cands = refs if u < n_ref else gens
        cands = cands[cands != u]
        tie = _VIRTUAL[1] if u < n_ref else _VIRTUAL[0]
        same.append(_Search(u, cands, rows[u][cands], below=(float(d_other[u]), tie)))
    _run(same, exact, memo, progress, desc, refine, refined, min_round, batch)
    nearest_same = np.array([s.exists for s in same])
    is_ref = np.arange(n) < n_ref
    nan = np.full(n, np.nan)
    d_ref, d_gen = np.where(is_ref, nan, d_other), np.where(is_ref, d_other, nan)
    i_ref = np.where(is_ref, -1, i_other)
    i_gen = np.where(is_ref, i_other - n_ref, -1)
    return Neighbours(n_ref, d_ref, i_ref, d_gen, i_gen, nearest_is_ref=nearest_same == is_ref), memo


def _one_level_at_a_time(refine, exact):
    """A round's requests ``{level: pairs}`` to ``{level: values}``, level by level."""

    def batch(requests):
        return {level: (refine[level - 1] if level <= len(refine) else exact)(pairs)
                for level, pairs in requests.items()}

    return batch


def _run(searches: list[_Search], exact, memo: dict, progress: bool, desc: str, refine=(),
         refined: list[dict] | None = None, min_round: int = 8, batch=None) -> None:
    """Drive searches in rounds of bound refinements and exact evaluations until all are done.

    A round with fewer than ``min_round`` requests is topped up with the next
    requests of its searches (see :meth:`_Search.ahead`). ``batch``, if given,
    computes a whole round at once (``{level: pairs}`` to ``{level: values}``,
    level ``len(refine) + 1`` being the exact distance), so that one pool can
    overlap the levels; by default each level is computed in turn.
    """
    from tqdm import tqdm

    refined = [{} for _ in refine] if refined is None else refined
    bar = tqdm(desc=desc, unit="pair", disable=not progress)
    active = searches
    while active:
        need: dict[int, set] = {}
        nxt = []
        for s in active:
            req = s.step(memo, refined)
            if req is not None:
                need.setdefault(req[0], set()).add(req[1])
                nxt.append(s)
        if nxt and len(nxt) < min_round:
            m = -(-min_round // len(nxt)) - 1
            for s in nxt:
                for level, key in s.ahead(memo, refined, m):
                    need.setdefault(level, set()).add(key)
        requests = {level: sorted(keys) for level, keys in sorted(need.items())}
        for level, values in (batch or _one_level_at_a_time(refine, exact))(requests).items():
            pairs = requests[level]
            if level <= len(refine):
                refined[level - 1].update(zip(pairs, map(float, values)))
            else:
                memo.update(zip(pairs, map(float, values)))
                bar.update(len(pairs))
        if refine:
            bar.set_postfix(bounded=sum(len(r) for r in refined), refresh=False)
        active = nxt
    bar.close()


def pruned_knn(queries: np.ndarray, candidates: np.ndarray, k: int, lower_bound_row, exact, memo: dict | None = None,
               progress: bool = False, desc: str = "pairs") -> list[list[tuple[float, int]]]:
    """The ``k`` nearest candidates of each query, exactly: ``[(distance, candidate), ...]`` per query."""
    memo = {} if memo is None else memo
    searches = []
    for u in queries:
        lb = lower_bound_row(int(u))
        keep = candidates[candidates != u]
        searches.append(_Search(int(u), keep, lb[keep], k))
    _run(searches, exact, memo, progress, desc)
    return [s.found for s in searches]


def full_neighbours(n_ref: int, n_gen: int, exact: Callable[[list[tuple[int, int]]], list[float]]):
    """The same from every pair (the unpruned reference). Returns Neighbours and the full matrix."""
    from .setmetrics import neighbours_from_matrices

    n = n_ref + n_gen
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    d = np.zeros((n, n))
    for (i, j), v in zip(pairs, exact(pairs)):
        d[i, j] = d[j, i] = v
    m_rr, m_gg, m_gr = d[:n_ref, :n_ref], d[n_ref:, n_ref:], d[n_ref:, :n_ref]
    return neighbours_from_matrices(m_rr, m_gg, m_gr), d
