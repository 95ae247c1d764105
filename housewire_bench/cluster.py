"""The bench's work on a Dask cluster: the batches the process pool maps, as futures.

:class:`DaskStatePool` stands in for :class:`.workers.StatePool`: the
:class:`.workers.PairState` (the clouds, the distance's record, the
refinement bounds) is scattered to every worker once, and the batches of
tasks of a round (bound rows, certificate pairs, exact pairs) go out as one
future per worker thread, balanced by their measured cost, each naming the
state, so a task carries only its pairs. Results are gathered in the
order the batches were given, and every value is computed by the same
function from the same task as in the pool, so the metrics are identical
to the pool's, bit for bit. A worker that dies mid-run costs only time: the
scheduler runs its tasks again on another worker.

The scheduler's active memory manager (on by default) drops the replicas of
the state that no waiting task needs, down to one, between rounds. So a
round may find the state on fewer workers than were given it, and its
tasks fetch it again: each worker keeps the state it computed with, k-d
trees and all (:func:`_held`), so a fetched copy costs its transfer, not the
trees again; and when the last worker holding it dies, the round is lost
with it (its futures cancelled) and :meth:`DaskStatePool.map` scatters the
state again and runs the round again. The ``LocalCluster`` of ``--scheduler
local`` is started without the memory manager
(:func:`housewire_data.format.cluster.dask_client`).

Nothing here imports Dask at module level; only a run with ``--scheduler``
reaches this module.
"""

from __future__ import annotations

import heapq
import time
import uuid
from concurrent.futures import CancelledError  # distributed's FutureCancelledError and FuturesCancelledError
from typing import TYPE_CHECKING

from housewire_data.format.cluster import keep_freed_memory

if TYPE_CHECKING:
    from .distances import Distance
    from .workers import PairState, Task

__all__ = ["DaskStatePool", "balance", "warm_up_workers"]


def _warm_up(distances: list[Distance]) -> None:
    import os

    keep_freed_memory()

    # POT imports torch for its torch backend unless told not to: seconds of a fresh
    # worker's start, and our workers give POT numpy arrays only
    os.environ.setdefault("POT_BACKEND_DISABLE_PYTORCH", "1")
    for d in distances:
        d.warm_up()


def warm_up_workers(client, distances: list[Distance]) -> list:
    """Start every worker's warm-up (imports, compiled kernels) of ``distances`` now,
    without waiting, so that it runs beside the client's own bounds instead of in
    the first tasks (the pool's workers inherit the parent's by fork).

    Returns
    -------
    list of distributed.Future
        One task pinned to each worker; keep them until the work is submitted
        (a future nobody holds is cancelled).
    """
    return [client.submit(_warm_up, distances, workers=[w], allow_other_workers=False, pure=False)
            for w in client.nthreads()]


#: Per worker process: the id and the state of the run it last computed for (:func:`_held`).
_held_state: tuple[str, PairState] | None = None


def _held(payload: tuple[str, PairState]) -> PairState:
    """The worker's own copy of a run's state: the first one it was given, with the k-d trees it has built.

    A copy fetched again (after the memory manager dropped the worker's
    replica) is the same state without its trees; one run's state is kept
    per worker process, replaced by the next run's, dropped by :func:`_forget`.
    """
    global _held_state
    if _held_state is None or _held_state[0] != payload[0]:
        _held_state = payload
    return _held_state[1]


def _forget(run: str) -> None:
    """Drop the state of run ``run`` from this worker (the run is over)."""
    global _held_state
    if _held_state is not None and _held_state[0] == run:
        _held_state = None


def _run_group(group: list[list[Task]], state: tuple[str, PairState]) -> list[tuple[list, float]]:
    """The values of each chunk of ``group`` and the seconds it took (what the pool learns costs from);
    ``state`` is the scattered ``(run id, PairState)``."""
    keep_freed_memory()  # a worker that joined (or restarted) after the warm-up
    state = _held(state)
    out = []
    for chunk in group:
        t = time.perf_counter()
        out.append((state.run(chunk), time.perf_counter() - t))
    return out


def balance(costs: list[float], bins: int) -> list[list[int]]:
    """Indices of ``costs`` in at most ``bins`` groups of about equal total cost.

    The longest-processing-time rule: costliest first, each into the group
    with the least so far (ties to the lowest group), so the costliest group
    is at most 4/3 of the best possible; each group keeps its indices in
    increasing order, and no group is empty.

    Parameters
    ----------
    costs : list of float
        (C,) the estimated cost of each item.
    bins : int

    Returns
    -------
    list of list of int
        min(bins, C) groups.
    """
    groups: list[list[int]] = [[] for _ in range(min(bins, len(costs)))]
    if not groups:
        return []
    heap = [(0.0, g) for g in range(len(groups))]
    for i in sorted(range(len(costs)), key=lambda i: (-costs[i], i)):
        load, g = heapq.heappop(heap)
        groups[g].append(i)
        heapq.heappush(heap, (load + costs[i], g))
    return [sorted(g) for g in groups]


class DaskStatePool:
    """A Dask cluster's workers, each with a copy of one :class:`.workers.PairState`.

    A round's chunks go out as one future per worker thread, balanced by
    their estimated cost (:func:`balance`): a future costs a round trip
    through the scheduler (15-40 ms on a loaded 2-core machine), and the
    pool's dynamic hand-out of one chunk at a time would pay it per chunk.
    The cost of a task of each level (a bound, a certificate, an exact
    distance) is learned from the seconds the workers report; before the
    first report, a level costs four times the one below it.

    Parameters
    ----------
    state : PairState
        Scattered to every worker (its k-d trees are not sent: each worker
        builds the ones it needs), again if the cluster loses it.
    client : distributed.Client
        Connected (:func:`housewire_data.format.cluster.dask_client`); not closed here.

    Attributes
    ----------
    seconds : dict
        Level to the mean seconds of one of its tasks, as measured so far.
    """

    #: Seconds an answer of the scheduler about its workers is used for (:meth:`threads`).
    REFRESH = 2.0
    #: Times a round is run again after its futures were cancelled (the state lost with its last holder).
    RETRIES = 3

    def __init__(self, state: PairState, client):
        self.client = client
        self._payload = (uuid.uuid4().hex, state)
        self.state = self._scatter()
        self.rescattered = 0  # rounds run again because the state was lost
        self._measured: dict[int, list[float]] = {}  # level -> [seconds, tasks]
        self._threads: list[str] | None = None
        self._asked = 0.0

    def _scatter(self):
        """The state (with this run's id) on every worker: its future."""
        return self.client.scatter([self._payload], broadcast=True, hash=False)[0]

    @property
    def seconds(self) -> dict[int, float]:
        """Level to the mean seconds of one of its tasks, as measured so far."""
        return {level: total / n for level, (total, n) in self._measured.items()}

    @staticmethod
    def _cost(chunk: list[Task], seconds: dict[int, float]) -> float:
        return sum(seconds.get(level, 4.0 ** level * 1e-3) for level, _, _ in chunk)

    def threads(self) -> list[str]:
        """One worker address per worker thread, as the scheduler last said.

        Asked again when the last answer is older than :attr:`REFRESH` seconds
        (an answer costs a round trip), so that workers that join, or come back
        at a new address after a restart, get their share of later rounds.
        """
        now = time.monotonic()
        if self._threads is None or now - self._asked > self.REFRESH:
            self._threads = [a for a, n in sorted(self.client.nthreads().items()) for _ in range(n)]
            self._asked = now
        return self._threads

    def map(self, chunks: list[list[Task]], chunksize: int | None = None) -> list[list]:
        """The values of every chunk of tasks, in order.

        Parameters
        ----------
        chunks : list of list of Task
            A round's chunks (each of tasks of one level).
        chunksize : int, optional
            Accepted for the process pool's signature and not used: the chunks
            are grouped by cost, one future per worker thread, each placed on
            its own worker if it is still there (any other otherwise, so a lost
            worker's future runs again elsewhere).

        Returns
        -------
        list of list
            Per chunk, the value of each task.
        """
        for attempt in range(self.RETRIES + 1):
            threads = self.threads()
            seconds = self.seconds
            picks = balance([self._cost(c, seconds) for c in chunks], max(1, len(threads)))
            futures = [self.client.submit(_run_group, [chunks[i] for i in p], state=self.state, pure=False,
                                          **({"workers": [threads[k]], "allow_other_workers": True} if threads else {}))
                       for k, p in enumerate(picks)]
            try:
                gathered = self.client.gather(futures)
                break
            except CancelledError:
                if attempt == self.RETRIES or self.state.status == "finished":
                    raise  # not a lost state (a closing client, a cancelled run): not ours to mend
                # the scheduler forgot the state with its last holder: scatter it again
                self.client.cancel(futures)
                self.state = self._scatter()
                self._threads = None
                self.rescattered += 1
        out: list = [None] * len(chunks)
        for p, results in zip(picks, gathered):
            for i, (values, took) in zip(p, results):
                out[i] = values
                self._learn(chunks[i], took)
        return out

    def _learn(self, chunk: list[Task], seconds: float) -> None:
        """Add a chunk's measured seconds to its level's mean (a chunk holds tasks of one level)."""
        if not chunk:
            return
        level = chunk[0][0]
        m = self._measured.setdefault(level, [0.0, 0])
        m[0] += seconds
        m[1] += len(chunk)

    def close(self) -> None:
        """Release the scattered state, and each worker's copy of it (the client stays connected)."""
        self.client.cancel([self.state])
        try:
            self.client.run(_forget, self._payload[0])
        except Exception:  # noqa: BLE001 - a worker gone or going: its copy goes with it
            pass
