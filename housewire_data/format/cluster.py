"""The one way housewire reaches a Dask cluster: ``--scheduler tcp://HOST:PORT`` or ``local``.

Both libraries that run on a cluster (the bench's exact distances, the
dataset build) connect through :func:`dask_client`; it lives beside the
format because that is the one module of ``housewire_data`` the bench may
import. ``distributed`` is imported here, inside the function, so that a run
without ``--scheduler`` never imports Dask.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

from .errors import ClusterError, UsageError

__all__ = ["DEFAULT_CONNECT_TIMEOUT", "dask_client"]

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
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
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
