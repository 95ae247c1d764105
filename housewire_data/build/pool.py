"""The resumable pool: a folder of RPLAN plans (or another :class:`InputSource`,
such as an ABC chunk) to a format v1 dataset.

Plans are processed in fixed chunks by a process pool. Each finished chunk is
written atomically under ``OUT/.partial/`` (its houses as a shard, its dropped
plans and repairs as JSON), so a killed run, started again with the same
parameters, skips the finished chunks and ends with the same bytes as an
uninterrupted run. The final dataset is assembled in plan order, split 9:1,
and written shards first, manifest last; ``.partial`` is then removed.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from housewire_data.format.dataset import DroppedInput, Manifest, write_dataset
from housewire_data.format.errors import FormatError, HousewireError
from housewire_data.format.files import atomic_write_bytes
from housewire_data.format.house import HouseSet
from housewire_data.format.shard import read_shard, write_shard
from housewire_data.format.version import __version__
from housewire_data.plans.check import plan_files
from housewire_data.plans.rplan import read_plan

from .house import BuildParams, build_house
from .split import split_by_hash, split_by_order, train_test

__all__ = ["DatasetOptions", "InputSource", "RPLAN", "build_one", "build_dataset"]


@dataclass(frozen=True)
class DatasetOptions:
    """How plans become a dataset, beyond the per-house parameters."""

    split_by_order: bool = False  # the authors' "first 90 % by id" instead of the seeded hash
    test_fraction: float = 0.1
    chunk_size: int = 64  # plans per resumable chunk
    shard_size: int = 10_000  # houses per output shard


def build_one(path: Path, params: BuildParams) -> tuple[Any, str | None, list[str]]:
    """One plan file: ``(house or None, reason dropped or None, repair notes)``. Never raises
    on bad input: an unreadable or degenerate plan is a reason."""
    try:
        plan = read_plan(path)
        house, notes = build_house(plan, params)
    except HousewireError as e:
        return None, str(e).removeprefix(f"{path}: "), []
    except Exception as e:  # a library failing on odd geometry must not stop a batch
        return None, f"unexpected {type(e).__name__}: {e}", []
    notes = list(plan.warnings) + notes
    if len(house.lines) >= params.max_segments:
        return None, f"{len(house.lines)} segments (keeping houses with fewer than {params.max_segments})", notes
    return house, None, notes


def _rplan_inputs(plans: Path) -> list[Path]:
    if not plans.is_dir():
        raise FormatError(f"{plans}: not a folder of RPLAN plans")
    files = plan_files(plans)
    if not files:
        raise FormatError(f"{plans}: no .png plans")
    return files


@dataclass(frozen=True)
class InputSource:
    """What a build reads: how its inputs are listed and how one becomes a house.

    The functions and the parameter class must be module-level (the pool
    sends them to its processes by name). ``params_type`` needs ``to_dict``,
    ``from_dict``, ``seed``, ``order`` and ``max_segments``.
    """

    name: str  # recorded in the manifest's parameters (except for "rplan", whose manifests predate it)
    unit: str  # of the progress bar
    list_inputs: Callable[[Path], list[Path]]  # the input folder to its inputs, in order; raises FormatError
    build_one: Callable[[Path, Any], tuple[Any, str | None, list[str]]]  # never raises on bad input
    params_type: type
    companions: Callable[[Path], list[Path]] | None = None  # other files an input reads (in the fingerprint)


#: RPLAN PNG plans (the default source).
RPLAN = InputSource("rplan", "plan", _rplan_inputs, build_one, BuildParams)


def _chunk_job(args: tuple, root: str | None = None) -> int:
    # args: (files, params, shard path, log path[, source]); root: the client's working
    # directory, against which a cluster worker (elsewhere) resolves the paths; the log
    # keeps them as given, so the manifest is the local one
    files, params_d, shard_path, log_path = args[:4]
    source = args[4] if len(args) > 4 else RPLAN
    if root is not None:  # on a Dask worker: glibc's thresholds as in a plain process
        from housewire_data.format.cluster import keep_freed_memory

        keep_freed_memory()
    here = Path(root) if root is not None else Path()
    params = source.params_type.from_dict(params_d)
    houses, log = [], {"dropped": [], "warnings": []}
    for f in files:
        house, reason, notes = source.build_one(here / f, params)
        if reason is not None:
            log["dropped"].append({"input": f, "reason": reason})
        else:
            houses.append(house)
        if notes:
            log["warnings"].append({"input": f, "reason": "; ".join(notes)})
    write_shard(here / shard_path, HouseSet.from_houses(houses, params.order))
    # the log is the chunk's completion mark: written last
    atomic_write_bytes(here / log_path, json.dumps(log).encode())
    return len(files)


def _run_on_cluster(jobs: list, bar, scheduler: str, workers: int | None, timeout: float) -> None:
    """Every chunk job as a task of a Dask cluster (see :func:`build_dataset`); a failed
    task raises here, and the chunks done so far stay done for a resumed run."""
    from housewire_data.format.cluster import dask_client

    with dask_client(scheduler, workers, timeout) as client:
        from distributed import as_completed

        futures = client.map(_chunk_job, jobs, root=os.getcwd(), pure=False)
        for f in as_completed(futures, loop=client.loop):
            bar.update(f.result())


def _fingerprint(files: list[Path], params: Any, options: DatasetOptions, source: InputSource = RPLAN) -> str:
    h = hashlib.sha256()
    h.update(json.dumps([params.to_dict(), options.chunk_size, __version__], sort_keys=True).encode())
    if source.companions is not None:
        files = [g for f in files for g in (f, *source.companions(f)) if g.exists()]
    for f in files:
        st = f.stat()
        h.update(f"{f.name}:{st.st_size}:{st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def build_dataset(
    plans: str | Path,
    out: str | Path = "dataset",
    params: BuildParams = BuildParams(),
    options: DatasetOptions = DatasetOptions(),
    workers: int | None = None,
    progress: bool = True,
    source: InputSource = RPLAN,
    scheduler: str | None = None,
    connect_timeout: float = 30.0,
) -> Manifest:
    """Build a dataset from a folder of RPLAN PNGs (see the module docstring).

    Parameters
    ----------
    plans : path
        A folder of ``<id>.png`` plans (or what ``source`` reads).
    out : path
        The dataset directory to write.
    params : BuildParams
        Or ``source.params_type``.
    workers : int, optional
        Processes (default: all cores); 1 runs in this process.
    source : InputSource
        What ``plans`` holds; ``RPLAN`` by default (``housewire_data.abc`` has ``ABC``).
    scheduler : str, optional
        A Dask scheduler (``tcp://HOST:PORT``, or ``local`` for a
        ``LocalCluster`` of ``workers`` processes): each chunk of plans is a
        task, its shard written by the worker into ``out`` (a folder every
        worker must see at the same path, as must ``plans``); the manifest is
        written here. The same bytes as a local build.
    connect_timeout : float
        Seconds to wait for ``scheduler``.

    Returns
    -------
    Manifest
    """
    from tqdm import tqdm

    plans, out = Path(plans), Path(out)
    files = source.list_inputs(plans)
    out.mkdir(parents=True, exist_ok=True)
    partial = out / ".partial"
    stamp = _fingerprint(files, params, options, source)
    mark = partial / "fingerprint"
    if partial.exists() and not (mark.exists() and mark.read_text().strip() == stamp):
        shutil.rmtree(partial)  # another input or other parameters: the chunks are not ours
    partial.mkdir(exist_ok=True)
    atomic_write_bytes(partial / "fingerprint", stamp.encode())

    cs = options.chunk_size
    chunks = [files[i : i + cs] for i in range(0, len(files), cs)]
    jobs = []
    for k, chunk in enumerate(chunks):
        shard, log = partial / f"chunk-{k:05d}.npz", partial / f"chunk-{k:05d}.json"
        if not log.exists():
            jobs.append(([str(f) for f in chunk], params.to_dict(), str(shard), str(log))
                        + ((source,) if source is not RPLAN else ()))
    done = len(files) - sum(len(j[0]) for j in jobs)
    asked, workers = workers, workers or os.cpu_count() or 1
    with tqdm(total=len(files), initial=done, desc="build-dataset", unit=source.unit, disable=not progress) as bar:
        if scheduler is not None and jobs:
            _run_on_cluster(jobs, bar, scheduler, asked, connect_timeout)
        elif workers == 1 or len(jobs) <= 1:
            for j in jobs:
                bar.update(_chunk_job(j))
        else:
            import multiprocessing as mp

            with mp.get_context().Pool(min(workers, len(jobs))) as pool:
                for n in pool.imap_unordered(_chunk_job, jobs):
                    bar.update(n)

    sets, dropped, warnings = [], [], []
    for k in range(len(chunks)):
        sets.append(read_shard(partial / f"chunk-{k:05d}.npz"))
        log = json.loads((partial / f"chunk-{k:05d}.json").read_text())
        dropped += [DroppedInput.from_dict(d) for d in log["dropped"]]
        warnings += [DroppedInput.from_dict(d) for d in log["warnings"]]
    houses = HouseSet.concat(sets)
    ids = houses.source
    is_test = split_by_order(ids, options.test_fraction) if options.split_by_order else split_by_hash(ids, params.seed, options.test_fraction)
    splits = train_test(houses, is_test)
    parameters = {
        **params.to_dict(),
        "split": "by-order" if options.split_by_order else "hash",
        "test_fraction": options.test_fraction,
        **({"plans": str(plans)} if source is RPLAN else {"source": source.name, source.name: str(plans)}),
        "inputs": len(files),
    }
    manifest = write_dataset(out, splits, parameters=parameters, dropped=dropped, warnings=warnings, shard_size=options.shard_size)
    keep = {s.file for s in manifest.shards}
    for stale in out.glob("*-[0-9][0-9][0-9][0-9][0-9].npz"):
        if stale.name not in keep:  # shards of an earlier, larger build
            stale.unlink()
    shutil.rmtree(partial)
    return manifest
