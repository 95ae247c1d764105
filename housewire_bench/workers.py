"""The work behind exact distances and bounds, and the processes that share it.

A :class:`PairState` holds everything a pair's value needs (the clouds, the
distance's record, the refinement bounds, k-d trees built on demand) and
computes tasks ``(level, pair, warm)``. The parent process computes through
its own; a :class:`StatePool` gives each worker process one copy, installed
once by the pool's initializer when the worker starts (by fork: nothing is
pickled), so a task carries only its pairs, never the clouds.
"""

from __future__ import annotations

import multiprocessing as mp
from typing import TYPE_CHECKING, Sequence

import numpy as np
from scipy.spatial import cKDTree

if TYPE_CHECKING:
    from .distances import Distance
    from .prune.emd_dual import DualEMDBound

__all__ = ["PairState", "StatePool"]

#: One task: ``(level, (i, j), warm)`` (see :meth:`PairState.task`).
Task = tuple[int, tuple[int, int], "np.ndarray | None"]


class PairState:
    """What computing a pair's exact distance or refinement bound needs.

    Parameters
    ----------
    distance : Distance
        The distance's record (:mod:`.distances`).
    clouds : sequence of (K, 3) float64
    refinements : sequence of DualEMDBound
        Refinement bounds of the pruned search, coarse to fine (levels ``1 .. R``).
    """

    def __init__(self, distance: Distance, clouds: Sequence[np.ndarray], refinements: Sequence[DualEMDBound] = ()):
        self.distance = distance
        self.clouds = clouds
        self.refinements = list(refinements)
        self._trees: dict[int, cKDTree] = {}

    def __getstate__(self) -> dict:
        # sent to a cluster's workers without its k-d trees: each builds the ones it needs
        return {**self.__dict__, "_trees": {}}

    def tree(self, i: int) -> cKDTree:
        """The k-d tree of cloud ``i`` (built once per process, when first needed)."""
        t = self._trees.get(i)
        if t is None:
            t = self._trees[i] = cKDTree(self.clouds[i])
        return t

    def task(self, level: int, pair: tuple[int, int], warm: np.ndarray | None = None):
        """A refinement bound (levels ``1 .. R``) or the exact distance (level ``R + 1``).

        The finest bound also returns its potentials (float32: a warm start needs
        no precision), which a later task for the pair's exact distance brings
        back as ``warm`` (see :class:`.distances.Distance`, ``pair``).

        Returns
        -------
        float, or (float, (K,) float32) at level ``R``
        """
        i, j = pair
        r = len(self.refinements)
        if level < r:
            return self.refinements[level - 1].pair(i, j)
        if level == r:
            bound, g = self.refinements[-1].certificate(i, j)
            return bound, g.astype(np.float32)
        return self.distance.pair(self, i, j, warm)

    def run(self, tasks: list[Task]) -> list:
        """The value of every task (see :meth:`task`), in order."""
        return [self.task(level, pair, warm) for level, pair, warm in tasks]


# The state of this process where it is a pool worker: set once, by the pool's
# initializer, in the worker only; the parent never sets it (it computes through
# its own PairState).
_worker_state: PairState | None = None


def _install(state: PairState) -> None:
    global _worker_state
    _worker_state = state


def _run(tasks: list[Task]) -> list:
    return _worker_state.run(tasks)


class StatePool:
    """Forked worker processes, each with its copy of one :class:`PairState`.

    Parameters
    ----------
    state : PairState
        Given to every worker as it starts (by fork, so not pickled).
    workers : int
    """

    def __init__(self, state: PairState, workers: int):
        self.pool = mp.get_context("fork").Pool(workers, initializer=_install, initargs=(state,))

    def map(self, chunks: list[list[Task]], chunksize: int | None = None) -> list[list]:
        """The values of every chunk of tasks, one pool task per ``chunksize`` chunks
        (``None``: the pool's default)."""
        return self.pool.map(_run, chunks, chunksize=chunksize)

    def close(self) -> None:
        """Stop the workers now (their work is done or no longer wanted)."""
        self.pool.terminate()
