"""Exact distances and refinement bounds for a pruned search's rounds: the disk
cache first, then a process pool."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Sequence

import numpy as np
from scipy.spatial import cKDTree

from .cache import PairCache, cloud_hash
from .prune.batch import Batch
from .workers import PairState, StatePool, Task

if TYPE_CHECKING:
    from .cluster import DaskStatePool
    from .config import BenchConfig
    from .distances import Distance
    from .prune.emd_dual import DualEMDBound

__all__ = ["ExactDistances"]


class ExactDistances(Batch):
    """One distance on a set of clouds, a search round at a time (a :class:`.prune.batch.Batch`).

    Exact values come from the disk cache where it has them, else from the
    distance's device backend or a pool of ``config.workers`` processes (the
    parent alone with one worker); refinement bounds (levels ``1 .. levels``)
    are computed in the same pool. Use it as a context manager: the pool
    lives inside the ``with``.

    Parameters
    ----------
    distance : Distance
        The record of the distance (:mod:`.distances`).
    clouds : sequence of (K, 3) float64
    config : BenchConfig
        ``workers``, ``device`` and ``cache`` are used.
    refinements : sequence of DualEMDBound, optional
        The refinement bounds, coarse to fine.
    client : distributed.Client, optional
        A Dask cluster to compute on instead of the process pool
        (:class:`.cluster.DaskStatePool`; ``workers`` is then its thread count).

    Attributes
    ----------
    levels : int
        ``len(refinements)``.
    workers : int
        Processes (or a cluster's worker threads) computing values.
    computed : int
        Exact values computed (not from the cache) so far.
    bounded : list of int
        Pairs bounded so far at each refinement level.
    """

    #: Potentials of the finest certificate kept for exact values to come (4 KB each at 1024 points).
    WARM_KEPT = 8192

    def __init__(self, distance: Distance, clouds: Sequence[np.ndarray], config: BenchConfig,
                 refinements: Sequence[DualEMDBound] = (), client=None):
        self.state = PairState(distance, clouds, refinements)
        self.levels = len(self.state.refinements)
        self.hashes = [cloud_hash(c) for c in clouds]
        self.cache = PairCache(config.cache, distance.name)
        self.client = client
        self.workers = (config.workers or os.cpu_count() or 1) if client is None else \
            max(1, sum(client.nthreads().values()))
        self.device = config.device
        self.on_device = distance.on_device if config.device != "cpu" else None
        self.pool: StatePool | DaskStatePool | None = None
        self.computed = 0
        self.bounded = [0] * self.levels
        self._warm: dict = {}  # pair -> the finest certificate's potentials, oldest first

    def __enter__(self) -> ExactDistances:
        if self.on_device is None and self.client is not None:
            from .cluster import DaskStatePool

            self.state.distance.warm_up()
            self.pool = DaskStatePool(self.state, self.client)
        elif self.workers > 1 and self.on_device is None:
            self.state.distance.warm_up()
            self.pool = StatePool(self.state, self.workers)
        return self

    def __exit__(self, *exc) -> None:
        if self.pool is not None:
            self.pool.close()

    def tree(self, i: int) -> cKDTree:
        """The k-d tree of cloud ``i`` in this process (built once)."""
        return self.state.tree(i)

    def canonical(self, pair: tuple[int, int]) -> tuple[int, int]:
        """``pair`` in the order its values are computed in: by cloud content hash, so
        that a pair's value never depends on which argument came first (an exact EMD
        is not bitwise symmetric) nor on which copy of a duplicated cloud is asked for."""
        i, j = pair
        return (i, j) if self.hashes[i] <= self.hashes[j] else (j, i)

    def _key(self, pair: tuple[int, int]) -> tuple[str, str]:
        return self.hashes[pair[0]], self.hashes[pair[1]]

    def __call__(self, requests: dict[int, list[tuple[int, int]]]) -> dict[int, list[float]]:
        """A search round: ``{level: pairs}`` to ``{level: values}`` (see :mod:`.prune.batch`).

        Every pair is computed in its :meth:`canonical` order, and pairs of the
        same two clouds (by content) once per level and round. Exact values
        (level ``levels + 1``) are cached (by content, so also across rounds).
        With refinement levels, each exact pair is a pool task of its own and
        the costliest tasks go first, so a round's few exact pairs run beside
        its many bounds instead of after them; the finest bound's potentials
        are kept to warm-start its pair's exact value.
        """
        top = self.levels + 1
        unique: dict[int, dict[tuple[str, str], tuple[int, int]]] = {}
        for level, pairs in requests.items():
            u = unique.setdefault(level, {})
            for p in pairs:
                c = self.canonical(p)
                u.setdefault(self._key(c), c)
        exact = list(unique.get(top, {}).values())
        known = {p: v for p, v in zip(exact, self._cached(exact)) if v is not None}
        todo = [p for p in exact if p not in known]
        values: dict = {}
        if self.on_device is not None:
            values.update(((top, p), v) for p, v in zip(todo, self._on_device(todo)))
            chunks: list[list[Task]] = []
        elif self.levels:
            chunks = [[(top, p, self._warm.pop(self._key(p), None))] for p in todo]
        else:
            chunks = [[(top, p, None) for p in c] for c in self._chunks(todo)]
        for level in sorted((lv for lv in requests if lv < top), reverse=True):
            self.bounded[level - 1] += len(requests[level])
            pairs = list(unique[level].values())
            chunks += [[(level, p, None) for p in chunk] for chunk in self._chunks(pairs)]
        for chunk, part in zip(chunks, self._map(chunks)):
            for (level, p, _), v in zip(chunk, part):
                if level == top - 1:  # the finest bound: keep its potentials for the pair's exact value
                    v, self._warm[self._key(p)] = v
                    if len(self._warm) > self.WARM_KEPT:
                        del self._warm[next(iter(self._warm))]
                values[(level, p)] = v
        if todo:
            self._store(todo, [values[(top, p)] for p in todo])
        values.update(((top, p), v) for p, v in known.items())
        return {level: [values[(level, unique[level][self._key(self.canonical(p))])] for p in pairs]
                for level, pairs in requests.items()}

    def _map(self, chunks: list[list[Task]]) -> list[list]:
        """The values of chunks of tasks: in the pool, or here where it would not pay."""
        n = sum(map(len, chunks))
        if self.pool is None or len(chunks) < 2 or (not self.levels and n < 2 * self.workers):
            return [self.state.run(c) for c in chunks]
        # with refinement levels a chunk is a pool task (the costly ones first); without, the
        # exact chunks are many small ones and the pool's default grouping of them is kept
        return self.pool.map(chunks, chunksize=1 if self.levels else None)

    def _on_device(self, pairs: list[tuple[int, int]]) -> list[float]:
        """Exact values by the distance's batched backend on ``device``, 256 pairs at a time."""
        clouds = self.state.clouds
        out: list[float] = []
        for s in range(0, len(pairs), 256):
            batch = pairs[s : s + 256]
            x = np.stack([clouds[i] for i, _ in batch])
            y = np.stack([clouds[j] for _, j in batch])
            out += self.on_device(x, y, device=self.device).tolist()
        return out

    def _cached(self, pairs: list[tuple[int, int]]) -> list[float | None]:
        """The disk cache's value of each pair (None where it has none)."""
        return [self.cache.get(self.hashes[i], self.hashes[j]) for i, j in pairs]

    def _store(self, pairs: list[tuple[int, int]], values: list[float]) -> None:
        """Computed exact values into the disk cache, and the count."""
        self.cache.add([(self.hashes[i], self.hashes[j], v) for (i, j), v in zip(pairs, values)])
        self.computed += len(pairs)

    def _chunks(self, items: list) -> list[list]:
        """Items in pool tasks: about four per worker, at most 64 items each."""
        size = max(1, min(64, len(items) // (4 * self.workers)))
        return [items[s : s + size] for s in range(0, len(items), size)]
