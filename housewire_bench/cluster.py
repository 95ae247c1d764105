"""The bench's work on a Dask cluster: the batches the process pool maps, as futures.

:class:`DaskStatePool` stands in for :class:`.workers.StatePool`: the
:class:`.workers.PairState` (the clouds, the distance's record, the
refinement bounds) is scattered to every worker once, and each batch of
tasks (bound rows, certificate pairs, exact pairs) is one future that
names it, so a task carries only its pairs. Results are gathered in the
order the batches were given, and every value is computed by the same
function from the same task as in the pool, so the metrics are identical
to the pool's, bit for bit. A worker that dies mid-run costs only time: the
scheduler runs its tasks again on another worker (the state has a replica
on every worker).

Nothing here imports Dask at module level; only a run with ``--scheduler``
reaches this module.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .distances import Distance
    from .workers import PairState, Task

__all__ = ["DaskStatePool", "warm_up_workers"]


def _warm_up(distances: list[Distance]) -> None:
    import os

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


def _run_group(group: list[list[Task]], state: PairState) -> list[list]:
    return [state.run(chunk) for chunk in group]


class DaskStatePool:
    """A Dask cluster's workers, each with a copy of one :class:`.workers.PairState`.

    Parameters
    ----------
    state : PairState
        Scattered to every worker once (its k-d trees are not sent: each
        worker builds the ones it needs).
    client : distributed.Client
        Connected (:func:`housewire_data.format.cluster.dask_client`); not closed here.

    Attributes
    ----------
    workers : int
        The cluster's worker threads when the pool was made (what batches are sized for).
    """

    def __init__(self, state: PairState, client):
        self.client = client
        self.workers = max(1, sum(client.nthreads().values()))
        self.state = client.scatter(state, broadcast=True, hash=False)

    def map(self, chunks: list[list[Task]], chunksize: int | None = None) -> list[list]:
        """The values of every chunk of tasks, in order.

        ``chunksize=None`` groups consecutive chunks as ``multiprocessing.Pool.map``
        does (about four futures per worker). ``chunksize=1`` (chunks given costliest
        first) deals the chunks round-robin into two futures per worker, so each
        future starts with its share of the costly ones: a future costs the
        scheduler a round trip (tens of milliseconds on a loaded machine), a pool
        task far less.
        """
        if chunksize == 1:
            g = min(len(chunks), 2 * self.workers)
            picks = [list(range(k, len(chunks), g)) for k in range(g)]
        else:
            if chunksize is None:
                chunksize, extra = divmod(len(chunks), 4 * self.workers)
                chunksize += bool(extra)
            chunksize = max(1, chunksize)
            picks = [list(range(s, min(s + chunksize, len(chunks)))) for s in range(0, len(chunks), chunksize)]
        futures = self.client.map(_run_group, [[chunks[i] for i in p] for p in picks], state=self.state, pure=False)
        out: list = [None] * len(chunks)
        for p, values in zip(picks, self.client.gather(futures)):
            for i, v in zip(p, values):
                out[i] = v
        return out

    def close(self) -> None:
        """Release the scattered state (the client stays connected)."""
        self.client.cancel([self.state])
