"""Nearest neighbours under an expensive distance, pruned by lower bounds.

For each shape of the union (references then samples) we need its nearest
reference and its nearest sample. Candidates are visited in increasing order
of a lower bound; the search stops as soon as the next bound exceeds the best
exact distance found (ties go to the lowest index, as the metrics require), so
the result is identical to the minimum over the full matrix.

Exact distances are requested in rounds: each unfinished search names the one
pair it needs next, the round's pairs are computed together (in parallel,
and each pair once, since the distances are symmetric), and the searches go
on. A search never needs a pair whose bound says it cannot win.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .setmetrics import Neighbours

__all__ = ["pruned_neighbours", "full_neighbours", "pruned_knn"]


class _Search:
    """The ``k`` nearest candidates of ``u`` (ties toward the lowest index)."""

    __slots__ = ("u", "order", "lb", "pos", "found", "k")

    def __init__(self, u: int, cands: np.ndarray, lb: np.ndarray, k: int = 1):
        self.u, self.k = u, k
        o = np.lexsort((cands, lb))  # by bound, then by index
        self.order, self.lb = cands[o], lb[o]
        self.pos = 0
        self.found: list[tuple[float, int]] = []  # the best (distance, index) pairs, sorted

    @property
    def best(self) -> float:
        return self.found[0][0] if self.found else np.inf

    @property
    def best_j(self) -> int:
        return self.found[0][1] if self.found else -1

    def step(self, memo: dict) -> tuple[int, int] | None:
        """Advance with what is known; return the pair needed next, or None when done."""
        while self.pos < len(self.order):
            j, lb = int(self.order[self.pos]), float(self.lb[self.pos])
            # sorted by (bound, index): once a bound passes the k-th best, nothing later can enter
            if len(self.found) == self.k and (lb, j) > self.found[-1]:
                break
            key = (self.u, j) if self.u < j else (j, self.u)
            d = memo.get(key)
            if d is None:
                return key
            self.found.append((d, j))
            self.found.sort()
            del self.found[self.k :]
            self.pos += 1
        return None


def pruned_neighbours(
    n_ref: int,
    n_gen: int,
    lower_bound_row: Callable[[int], np.ndarray],
    exact: Callable[[list[tuple[int, int]]], list[float]],
    memo: dict | None = None,
    progress: bool = False,
    desc: str = "pairs",
) -> tuple[Neighbours, dict]:
    """Nearest reference and nearest sample of every shape of the union.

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

    Returns
    -------
    Neighbours, and the memo of every exact distance computed or reused.
    """
    n = n_ref + n_gen
    memo = {} if memo is None else memo
    searches = []
    refs, gens = np.arange(n_ref), np.arange(n_ref, n)
    for u in range(n):
        lb = lower_bound_row(u)
        for cands in (refs, gens):
            keep = cands[cands != u]
            searches.append(_Search(u, keep, lb[keep]))
    _run(searches, exact, memo, progress, desc)
    d_ref = np.empty(n)
    i_ref = np.empty(n, dtype=np.int64)
    d_gen = np.empty(n)
    i_gen = np.empty(n, dtype=np.int64)
    for k, s in enumerate(searches):
        u, to_ref = divmod(k, 2)
        if to_ref == 0:
            d_ref[u], i_ref[u] = s.best, s.best_j
        else:
            d_gen[u], i_gen[u] = s.best, s.best_j - n_ref
    return Neighbours(n_ref, d_ref, i_ref, d_gen, i_gen), memo


def _run(searches: list[_Search], exact, memo: dict, progress: bool, desc: str) -> None:
    """Drive searches in rounds of exact evaluations until all are done."""
    from tqdm import tqdm

    bar = tqdm(desc=desc, unit="pair", disable=not progress)
    active = searches
    while active:
        need = set()
        nxt = []
        for s in active:
            key = s.step(memo)
            if key is not None:
                need.add(key)
                nxt.append(s)
        if need:
            pairs = sorted(need)
            for key, d in zip(pairs, exact(pairs)):
                memo[key] = float(d)
            bar.update(len(pairs))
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
