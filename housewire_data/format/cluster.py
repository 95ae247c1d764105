"""The one way housewire reaches a Dask cluster: ``--scheduler tcp://HOST:PORT`` or ``local``.

Both libraries that run on a cluster (the bench's exact distances, the
dataset build) connect through :func:`dask_client`; it lives beside the
format because that is the one module of ``housewire_data`` the bench may
import. ``distributed`` is imported here, inside the function, so that a run
without ``--scheduler`` never imports Dask.

:func:`keep_freed_memory` is what both libraries' tasks call first on a
worker: the allocator settings a Dask nanny gives its worker slow numpy down.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

from .errors import ClusterError, UsageError

__all__ = ["DEFAULT_CONNECT_TIMEOUT", "dask_client", "keep_freed_memory"]

#: Seconds to wait for a scheduler before giving up (``--connect-timeout``).
DEFAULT_CONNECT_TIMEOUT = 30.0


@contextmanager
def dask_client(scheduler: str, workers: int | None = None,
                timeout: float = DEFAULT_CONNECT_TIMEOUT) -> Iterator:
    """A ``distributed.Client`` for the duration of the ``with``.

    Parameters
    ----------
    scheduler : str
        ``tcp://HOST:PORT`` of a running scheduler (``dask scheduler``,
        dask-jobqueue), or ``local``: a ``LocalCluster`` of ``workers``
        single-threaded worker processes on this machine, stopped at the end.
    workers : int, optional
        With ``local``: worker processes (default: all cores); else unused.
    timeout : float
        Seconds to wait for the scheduler.

    Raises
    ------
    ClusterError
        No scheduler answered at ``scheduler`` within ``timeout`` (one line,
        naming the address).
    UsageError
        ``distributed`` is not installed.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError as e:  # pragma: no cover - a regular dependency
        raise UsageError(f"--scheduler needs the package distributed (pip install distributed): {e}") from None
    cluster = None
    try:
        if scheduler == "local":
            import dask

            # without the active memory manager, which would drop the bench's scattered state from all
            # workers but one between rounds (each round's tasks then fetching it again); a local build
            # scatters nothing, so it runs the same either way
            with dask.config.set({"distributed.scheduler.active-memory-manager.start": False}):
                cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                       processes=True, host="127.0.0.1", dashboard_address=None)
            client = Client(cluster, timeout=timeout, set_as_default=False)
        else:
            client = Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        if cluster is not None:
            cluster.close()
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ClusterError(f"scheduler {scheduler}: no Dask scheduler reached within {timeout:g} s ({first})") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


#: glibc's mallopt parameters (malloc.h) and what this module sets them to on a worker.
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_MMAP_THRESHOLD = 32 * 2**20
_TRIM_THRESHOLD = 64 * 2**20
_allocator_tuned: bool | None = None  # None: not tried yet in this process


def keep_freed_memory() -> bool:
    """Let glibc's malloc reuse freed blocks of up to 32 MiB instead of unmapping them (tried once per process).

    A Dask nanny starts its worker with ``MALLOC_TRIM_THRESHOLD_=65536``,
    and setting any threshold turns off glibc's growing mmap threshold: each
    large temporary array (of a bound or an exact distance of the bench) is
    then mapped and faulted in afresh, which made the bench's tasks 20-40 %
    slower in a Dask worker than in a pool worker (measured: an exact EMD at
    1024 points 50 against 38 ms, a certificate 19 against 14 ms). Setting the
    thresholds to the top of glibc's own dynamic range (mmap 32 MiB, trim
    64 MiB) gives the pool's speed back, for the rest of the worker's life:
    a worker then keeps up to 64 MiB of freed memory for reuse instead of
    handing it back at once. Nothing is done where glibc is not the C library.

    Returns
    -------
    bool
        Whether the thresholds are set (now or by an earlier call).
    """
    global _allocator_tuned
    if _allocator_tuned is None:
        _allocator_tuned = False
        try:
            import ctypes

            libc = ctypes.CDLL("libc.so.6")
            _allocator_tuned = bool(libc.mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD)) and \
                bool(libc.mallopt(_M_TRIM_THRESHOLD, _TRIM_THRESHOLD))
        except (OSError, AttributeError):
            pass
    return _allocator_tuned
