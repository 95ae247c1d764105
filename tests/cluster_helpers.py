"""Real Dask clusters for the tests: ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1,
started and stopped by the test that asks for them."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

__all__ = ["DASK", "dask_env", "dask_processes", "free_port"]

ROOT = Path(__file__).resolve().parents[1]
#: The venv's ``dask`` command (``.venv/bin/dask`` under ``make test``).
DASK = Path(sys.executable).parent / "dask"


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def dask_env() -> dict:
    """The environment of a subprocess that imports this checkout (a dask worker, ``python -m hwire``)."""
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
            "OMP_NUM_THREADS": "1"}


@contextmanager
def dask_processes(n_workers: int):
    """``dask scheduler`` and ``n_workers`` single-threaded ``dask worker`` processes (no nanny,
    so that a worker's pid is the process that computes), named ``w0``, ``w1``, ...

    Yields ``(address, {name: Popen})`` once every worker has registered. They run in ``/``,
    not in the tests' folder, as a cluster's workers would: paths must not be relative.
    """
    from distributed import Client

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], env=dask_env(), cwd="/", stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    workers = {}
    try:
        for k in range(n_workers):
            workers[f"w{k}"] = subprocess.Popen(
                [str(DASK), "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host",
                 "127.0.0.1", "--name", f"w{k}"], env=dask_env(), cwd="/", stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL)
        with Client(address, timeout=60) as c:
            c.wait_for_workers(n_workers, timeout=60)
        yield address, workers
    finally:
        # the workers first, while their scheduler still answers their goodbye (a worker whose scheduler
        # has gone retries it until its connect timeout), then the scheduler
        for group in (list(workers.values()), [scheduler]):
            for p in group:
                if p.poll() is None:
                    p.terminate()
            for p in group:
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


