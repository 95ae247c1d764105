"""The whole benchmark: the numbers of the paper's Table 1 for samples against
references (point clouds, exact CD and EMD through pruned nearest
neighbours, COV / MMD / 1-NN, connectivity)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack
from typing import Callable, Sequence

import numpy as np

from .clouds import point_clouds
from .config import METRICS, BenchConfig
from .connectivity import component_count, component_kld, cvp
from .distances import DISTANCES, distance_for
from .exact import ExactDistances
from .progress import Progress, tqdm_progress
from .prune.search import full_neighbours, pruned_neighbours
from .refaugment import augment_references
from .setmetrics import Neighbours, from_neighbours, neighbours_from_matrices, per_shape

# METRICS, BenchConfig and point_clouds are defined beside (config, clouds) and
# named here too: callers have always imported them from this module.
__all__ = ["METRICS", "BenchConfig", "point_clouds", "evaluate"]


def _set_metrics(metric: str, clouds: Sequence[np.ndarray], n_ref: int, n_gen: int, config: BenchConfig,
                 progress: Progress | None = None, client=None) -> tuple[dict[str, float], dict, Neighbours]:
    """COV, MMD and 1-NN on one exact distance.

    Parameters
    ----------
    metric : str
        ``cd`` or ``emd`` (exact: ``config.emd_variant`` ``w1`` or ``w2sq``,
        :func:`.distances.distance_for`).
    clouds : sequence of (K, 3) float64
        References first (``n_ref``), then samples (``n_gen``).
    config : BenchConfig
    progress : Progress, optional
    client : distributed.Client, optional
        A Dask cluster computing the bounds and exact pairs (else the process pool).

    Returns
    -------
    metrics : dict
        ``COV-CD`` (%), ``MMD-CD`` (scaled: x 10^3 for CD, x 10^2 for EMD) and
        ``1-NN-CD`` (%), or the same for EMD.
    info : dict
        ``pairs_total``, ``pairs_computed`` (exact, not from the cache) and,
        with refinement bounds, ``pairs_bounded`` per bound.
    neighbours : Neighbours
        The nearest decisions, with their tie counts.
    """
    distance = distance_for(metric, config.emd_variant)  # the record, chosen once: nothing below depends on the name
    refinements = distance.refinements(clouds) if config.prune else {}
    with ExactDistances(distance, clouds, config, list(refinements.values()), client) as exact:
        if config.prune:
            bound = distance.lower_bound(clouds, exact.tree)
            nb, _ = pruned_neighbours(n_ref, n_gen, bound.row, exact, progress=progress,
                                      desc=f"exact {metric.upper()}", min_round=4 * exact.workers)
        else:
            nb, _ = full_neighbours(n_ref, n_gen, exact)
        n = n_ref + n_gen
        info = {"pairs_total": n * (n - 1) // 2, "pairs_computed": exact.computed}
        if refinements:
            info["pairs_bounded"] = dict(zip(refinements, exact.bounded))
    return _scaled(metric, nb, distance.scale), info, nb


def _scaled(metric: str, nb: Neighbours, scale: float) -> dict[str, float]:
    m = from_neighbours(nb)
    tag = metric.upper()
    return {f"COV-{tag}": m["COV"], f"MMD-{tag}": m["MMD"] * scale, f"1-NN-{tag}": m["1-NN"]}


def _approx_set_metrics(clouds: Sequence[np.ndarray], n_ref: int, n_gen: int, config: BenchConfig,
                        progress: Progress | None = None) -> tuple[dict[str, float], dict, Neighbours]:
    """COV, MMD and 1-NN on PVD's approxmatch EMD, every pair computed, in the
    argument order of PVD's ``compute_all_metrics``.

    ``M_rs[r, s] = A(ref r, sample s)`` (the reference cloud first) gives COV and
    MMD; 1-NN takes each shape's nearest in the union from the full matrices
    ``M_rr[a, b] = A(ref a, ref b)``, ``M_ss`` alike and ``M_rs`` (PVD's ``knn``
    takes column ``c``'s minimum over rows: candidate first, the shape decided
    second), not symmetrized; ties toward the lowest index. On a seeded
    subsample of ``config.approx_check`` reference-sample pairs the values are
    compared with the exact optimum of the same squared cost (``info``).
    """
    from .approxmatch import approxmatch_matrix
    from .emd import emd_w2sq

    refs, gens = np.arange(n_ref), np.arange(n_ref, n_ref + n_gen)
    kw = {"device": config.device, "dtype": config.approx_dtype, "progress": progress, "threads": config.workers}
    m_rs = approxmatch_matrix(clouds, refs, gens, desc="approxmatch EMD: reference-sample", **kw)
    m_rr = approxmatch_matrix(clouds, refs, refs, skip_same=True, desc="approxmatch EMD: reference-reference", **kw)
    m_ss = approxmatch_matrix(clouds, gens, gens, skip_same=True, desc="approxmatch EMD: sample-sample", **kw)
    # row u of each matrix below: shape u's distances to its candidates, A(candidate, u)
    nb = neighbours_from_matrices(m_rr.T, m_ss.T, m_rs.T, m_rg=m_rs)
    total = n_ref * n_gen + n_ref * (n_ref - 1) + n_gen * (n_gen - 1)
    info: dict = {"pairs_total": total, "pairs_computed": total}
    k = min(config.approx_check, n_ref * n_gen)
    if k > 0:
        rng = np.random.default_rng([config.seed, 16])
        picks = rng.choice(n_ref * n_gen, size=k, replace=False)
        ratios = []
        for p in picks:
            r, g = divmod(int(p), n_gen)
            exact = emd_w2sq(clouds[r], clouds[n_ref + g])
            if exact > 0:
                ratios.append(m_rs[r, g] / exact)
        if ratios:
            info["approxmatch_vs_w2sq"] = {"pairs": len(ratios), "median": float(np.median(ratios)),
                                           "max": float(np.max(ratios))}
    return _scaled("emd", nb, 1e2), info, nb


def _connect_soon(config: BenchConfig, exact: list[str], stack: ExitStack) -> Callable[[], object]:
    """Start connecting to ``config.scheduler`` now, in a thread (a ``LocalCluster``'s workers
    start beside the point clouds), closed with ``stack``.

    Parameters
    ----------
    config : BenchConfig
        ``scheduler``, ``workers``, ``connect_timeout`` and ``emd_variant`` are used.
    exact : list of str
        The exact distances (``cd``, ``emd``) the workers are to warm up.
    stack : ExitStack
        Closes the client (and a ``LocalCluster``) when it closes, whether or
        not the client was ever asked for; a connection still being made is
        waited for first (at most ``connect_timeout``).

    Returns
    -------
    callable
        Waits for the client and returns it, its workers warming up since it
        connected (their futures held until ``stack`` closes); raises what
        connecting raised (a ``ClusterError``).
    """
    from housewire_data.format.cluster import dask_client

    from .cluster import warm_up_workers

    def enter():
        cm = dask_client(config.scheduler, config.workers, config.connect_timeout)
        client = cm.__enter__()
        try:
            warming = warm_up_workers(client, [distance_for(w, config.emd_variant) for w in exact])
        except BaseException:
            cm.__exit__(None, None, None)
            raise
        return cm, client, warming

    thread = ThreadPoolExecutor(1, thread_name_prefix="hwire-connect")
    pending = thread.submit(enter)
    thread.shutdown(wait=False)

    def close() -> None:  # whatever happens before the client is used, it is closed with the stack
        try:
            cm, _, warming = pending.result()
        except BaseException:  # noqa: BLE001 - raised to the caller by the getter already, or not wanted
            return
        try:
            warming.clear()
        finally:  # a second Ctrl-C here still stops the cluster
            cm.__exit__(None, None, None)

    stack.callback(close)
    return lambda: pending.result()[1]


def evaluate(samples: Sequence[tuple[np.ndarray, np.ndarray]], reference: Sequence[tuple[np.ndarray, np.ndarray]],
             config: BenchConfig = BenchConfig(), progress: Progress | None = None) -> tuple[dict[str, float], dict]:
    """Table 1's metrics of ``samples`` against ``reference``.

    Parameters
    ----------
    samples, reference : sequence of (vertices (V, 3), lines (L, 2))
    config : BenchConfig
        With ``scheduler``, the exact distances and bounds run on that Dask
        cluster (connected once for the run), with the same results.
    progress : Progress, optional
        Told how the exact distances advance (see :mod:`.progress`); by default
        progress bars where ``config.progress`` is true, else nothing.

    Returns
    -------
    metrics : dict
        ``COV-CD``, ``COV-EMD`` (%), ``MMD-CD`` (x 10^3), ``MMD-EMD`` (x 10^2),
        ``1-NN-CD``, ``1-NN-EMD`` (%), ``2L-CVP``, ``3L-CVP`` (%), ``KLD``, for
        the metrics asked for.
    info : dict
        Per distance: the pairs computed out of all pairs, ``ties`` (the nearest
        decisions a tie decided, :class:`.setmetrics.Neighbours`) and
        ``per_shape`` (:func:`.setmetrics.per_shape`; with references augmented,
        the scored references are the copies, :mod:`.refaugment`).
    """
    if progress is None and config.progress:
        progress = tqdm_progress()
    metrics: dict[str, float] = {}
    info: dict = {}
    n_ref, n_gen = len(reference), len(samples)
    wanted = [m for m in DISTANCES if m in config.metrics]
    if wanted:
        if n_ref < 1 or n_gen < 1:
            raise ValueError("COV, MMD and 1-NN need at least one sample and one reference")
        with ExitStack() as stack:
            exact = [m for m in wanted if m != "emd" or config.emd_variant != "approxmatch"]
            # one connection for the run, made while the point clouds are drawn
            get_client = _connect_soon(config, exact, stack) if config.scheduler is not None and exact else None
            scored, _ = augment_references(reference, config.reference_augment, config.seed)
            n_scored = len(scored)
            clouds = point_clouds(list(scored) + list(samples), config)
            for metric in wanted:
                if metric not in exact:
                    m, info[metric], nb = _approx_set_metrics(clouds, n_scored, n_gen, config, progress)
                else:
                    m, info[metric], nb = _set_metrics(metric, clouds, n_scored, n_gen, config, progress,
                                                       get_client() if get_client else None)
                info[metric]["ties"] = nb.ties
                info[metric]["per_shape"] = per_shape(nb)
                metrics.update(m)
    if "cvp" in config.metrics:
        metrics["2L-CVP"], metrics["3L-CVP"] = cvp(samples)
    if "kld" in config.metrics:
        ref_counts = np.array([component_count(v, l) for v, l in reference])
        gen_counts = np.array([component_count(v, l) for v, l in samples])
        metrics["KLD"] = component_kld(ref_counts, gen_counts)
    return metrics, info
