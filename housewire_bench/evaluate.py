"""The whole benchmark: point clouds, exact CD and EMD, pruned nearest
neighbours, COV / MMD / 1-NN, connectivity; the numbers of the paper's Table 1."""

from __future__ import annotations

import dataclasses
import functools
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.spatial import cKDTree

from .bounds import DualEMDBound, ProjectionEMDBound, VoxelCDBound
from .cache import PairCache, cloud_hash
from .chamfer import chamfer_bruteforce_torch, chamfer_trees
from .connectivity import component_count, component_kld, cvp
from .emd import emd_exact
from .normalize import normalize_points
from .sampling import sample_points
from .search import full_neighbours, pruned_neighbours
from .setmetrics import from_neighbours

__all__ = ["METRICS", "BenchConfig", "point_clouds", "cloud_tree", "ExactDistances", "evaluate"]

METRICS = ("cd", "emd", "cvp", "kld")


@dataclass(frozen=True)
class BenchConfig:
    points: int = 4096  # points per house, as the paper
    sampling: str = "random"  # random | stratified
    seed: int = 0
    normalize: str = "bbox"  # bbox | none
    metrics: tuple[str, ...] = METRICS
    workers: int | None = None  # processes for exact distances (default: all cores)
    device: str = "cpu"  # cpu | cuda: CD by batched brute force in torch on that device
    cache: str | None = None  # folder for the pair-distance cache
    prune: bool = True  # lower-bound pruning (identical results, far fewer exact pairs)
    progress: bool = True

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["metrics"] = list(self.metrics)
        d["cd"] = "squared Euclidean, mean per direction, summed (PointFlow); x 10^3"
        d["emd"] = ("exact W1 (mean matched Euclidean distance): shortest augmenting paths from a dual certificate, "
                    "each matching proven optimal by its potentials (else POT network simplex); x 10^2")
        return d


def point_clouds(houses: Sequence[tuple[np.ndarray, np.ndarray]], config: BenchConfig) -> list[np.ndarray]:
    """One normalized cloud per house; house ``i`` (of the union, references first)
    is sampled from ``(seed, i)``."""
    return [
        normalize_points(sample_points(v, l, config.points, config.sampling, config.seed, i), v, config.normalize)
        for i, (v, l) in enumerate(houses)
    ]


# Worker state, inherited through fork: the clouds and lazily built trees.
_CLOUDS: list[np.ndarray] = []
_TREES: dict[int, cKDTree] = {}
_DUALS: list[DualEMDBound] = []


def cloud_tree(i: int) -> cKDTree:
    """The k-d tree of cloud ``i`` of the clouds in use (built once per process)."""
    t = _TREES.get(i)
    if t is None:
        t = _TREES[i] = cKDTree(_CLOUDS[i])
    return t


def _cd_chunk(pairs):
    return [chamfer_trees(_CLOUDS[i], _CLOUDS[j], cloud_tree(i), cloud_tree(j)) for i, j in pairs]


def _emd_chunk(pairs):
    return [emd_exact(_CLOUDS[i], _CLOUDS[j]) for i, j in pairs]


def _task(level, i, j, warm=None):
    """A dual bound (levels 1 .. len(duals)) or the exact EMD.

    The finest bound also returns its potentials (float32: a warm start needs
    no precision), and the exact EMD starts from ``warm``, those potentials, or
    recomputes them where the parent no longer holds them.
    """
    if level < len(_DUALS):
        return _DUALS[level - 1].pair(i, j)
    if level == len(_DUALS):
        bound, g = _DUALS[-1].pair_and_potentials(i, j)
        return bound, g.astype(np.float32)
    return emd_exact(_CLOUDS[i], _CLOUDS[j], _DUALS[-1].potentials(i, j) if warm is None else warm)


def _task_chunk(tasks):
    """EMD tasks ``(level, (i, j), warm)`` (see :func:`_task`)."""
    return [_task(level, i, j, warm) for level, (i, j), warm in tasks]


class ExactDistances:
    """Exact distances for lists of pairs: the disk cache first, then a process pool.

    With ``duals`` (EMD: dual bounds from coarse to fine), :meth:`refiners`
    gives one function per bound from lists of pairs to values, computed in the
    same pool, and :meth:`batch` computes a search round's bounds and exact
    values together.
    """

    def __init__(self, metric: str, clouds, config: BenchConfig, duals: Sequence[DualEMDBound] = ()):
        self.metric, self.config = metric, config
        self.hashes = [cloud_hash(c) for c in clouds]
        self.cache = PairCache(config.cache, metric)
        self.workers = config.workers or os.cpu_count() or 1
        self.pool = None
        self.computed = 0
        self.bounded = [0] * len(duals)
        self.clouds = clouds
        self.duals = list(duals)
        self._warm: dict = {}  # pair -> the finest certificate's potentials, oldest first

    def __enter__(self):
        global _CLOUDS, _TREES, _DUALS
        _CLOUDS, _TREES, _DUALS = self.clouds, {}, self.duals
        if self.workers > 1 and not (self.metric == "cd" and self.config.device != "cpu"):
            import multiprocessing as mp

            if self.metric == "emd":  # compile (or load) the matching once here, not in every worker
                emd_exact(np.zeros((2, 3)), np.eye(2, 3))

            self.pool = mp.get_context("fork").Pool(self.workers)
        return self

    def __exit__(self, *exc):
        if self.pool is not None:
            self.pool.terminate()

    def __call__(self, pairs: list[tuple[int, int]]) -> list[float]:
        out = self._cached(pairs)
        todo = [k for k, v in enumerate(out) if v is None]
        if todo:
            need = [pairs[k] for k in todo]
            values = self._compute(need)
            self._store(need, values)
            for k, v in zip(todo, values):
                out[k] = v
        return out  # type: ignore[return-value]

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

    def _compute(self, pairs):
        if self.metric == "cd" and self.config.device != "cpu":
            out = []
            for s in range(0, len(pairs), 256):
                batch = pairs[s : s + 256]
                x = np.stack([_CLOUDS[i] for i, _ in batch])
                y = np.stack([_CLOUDS[j] for _, j in batch])
                out += chamfer_bruteforce_torch(x, y, device=self.config.device).tolist()
            return out
        return self._map(_cd_chunk if self.metric == "cd" else _emd_chunk, pairs)

    def refiners(self) -> list:
        """One function per dual bound, coarse to fine: pairs to bounds (through
        :meth:`batch`; not cached: cheap next to exact values)."""
        return [functools.partial(self._level, level) for level in range(1, len(self.duals) + 1)]

    def _level(self, level: int, pairs: list) -> list:
        return self.batch({level: pairs})[level]

    #: Potentials of the finest certificate kept for exact EMDs to come (4 KB each).
    WARM_KEPT = 8192

    def batch(self, requests: dict[int, list]) -> dict[int, list]:
        """One round of a pruned search in one pool map (see ``search._run``).

        ``{level: pairs}`` to ``{level: values}``: levels 1 .. ``len(duals)`` are
        the dual bounds, ``len(duals) + 1`` the exact distance (cached). Each
        exact pair is a task of its own and the costliest tasks go first, so a
        round's few exact pairs run beside its many bounds instead of after them.
        """
        top = len(self.duals) + 1
        if not self.duals:
            return {top: self(requests[top])} if top in requests else {}
        exact_pairs = requests.get(top, [])
        known = {p: v for p, v in zip(exact_pairs, self._cached(exact_pairs)) if v is not None}
        todo = [p for p in exact_pairs if p not in known]
        chunks = [[(top, p, self._warm.pop(p, None))] for p in todo]
        for level in sorted((lv for lv in requests if lv < top), reverse=True):
            pairs = requests[level]
            self.bounded[level - 1] += len(pairs)
            chunks += [[(level, p, None) for p in chunk] for chunk in self._chunks(pairs)]
        if self.pool is None or len(chunks) < 2:
            parts = [_task_chunk(c) for c in chunks]
        else:
            parts = self.pool.map(_task_chunk, chunks, chunksize=1)
        values = {}
        for chunk, part in zip(chunks, parts):
            for (level, p, _), v in zip(chunk, part):
                if level == top - 1:  # the finest bound: keep its potentials for the pair's exact EMD
                    v, self._warm[p] = v
                    if len(self._warm) > self.WARM_KEPT:
                        del self._warm[next(iter(self._warm))]
                values[(level, p)] = v
        if todo:
            self._store(todo, [values[(top, p)] for p in todo])
        return {level: [known[p] if level == top and p in known else values[(level, p)] for p in pairs]
                for level, pairs in requests.items()}

    def _map(self, fn, pairs):
        if self.pool is None or len(pairs) < 2 * self.workers:
            return fn(pairs)
        return [v for part in self.pool.map(fn, self._chunks(pairs)) for v in part]


#: Voxel cells of the EMD dual bounds, coarse to fine (see ``bounds.DualEMDBound``):
#: measured at 1024 points, about 92 % and 97 % of the exact value, 7 and 20 ms a pair.
DUAL_CELLS = (8, 20)


def _set_metrics(metric: str, clouds, n_ref: int, n_gen: int, config: BenchConfig) -> tuple[dict, dict]:
    duals = [DualEMDBound(clouds, cells) for cells in DUAL_CELLS] if metric == "emd" and config.prune else []
    with ExactDistances(metric, clouds, config, duals) as exact:
        if config.prune:
            if metric == "cd":
                bound = VoxelCDBound(clouds, [cloud_tree(i) for i in range(len(clouds))])
            else:
                bound = ProjectionEMDBound(clouds)
            nb, _ = pruned_neighbours(n_ref, n_gen, bound.row, exact, progress=config.progress,
                                      desc=f"exact {metric.upper()}", refine=exact.refiners(),
                                      min_round=4 * exact.workers, batch=exact.batch)
        else:
            nb, _ = full_neighbours(n_ref, n_gen, exact)
        n = n_ref + n_gen
        info = {"pairs_total": n * (n - 1) // 2, "pairs_computed": exact.computed}
        if duals:
            info["pairs_bounded"] = dict(zip([f"dual-{c}" for c in DUAL_CELLS], exact.bounded))
    return from_neighbours(nb), info


def evaluate(samples: Sequence[tuple[np.ndarray, np.ndarray]], reference: Sequence[tuple[np.ndarray, np.ndarray]],
             config: BenchConfig = BenchConfig()) -> tuple[dict[str, float], dict]:
    """Table 1's metrics of ``samples`` against ``reference``.

    Parameters
    ----------
    samples, reference : sequence of (vertices (V, 3), lines (L, 2))

    Returns
    -------
    metrics : dict
        ``COV-CD``, ``COV-EMD`` (%), ``MMD-CD`` (x 10^3), ``MMD-EMD`` (x 10^2),
        ``1-NN-CD``, ``1-NN-EMD`` (%), ``2L-CVP``, ``3L-CVP`` (%), ``KLD``, for
        the metrics asked for.
    info : dict
        Exact pairs computed per distance, out of all pairs.
    """
    metrics: dict[str, float] = {}
    info: dict = {}
    n_ref, n_gen = len(reference), len(samples)
    wanted = set(config.metrics)
    if wanted & {"cd", "emd"}:
        if n_ref < 1 or n_gen < 1:
            raise ValueError("COV, MMD and 1-NN need at least one sample and one reference")
        clouds = point_clouds(list(reference) + list(samples), config)
        for metric, scale in (("cd", 1e3), ("emd", 1e2)):
            if metric not in wanted:
                continue
            m, info[metric] = _set_metrics(metric, clouds, n_ref, n_gen, config)
            tag = metric.upper()
            metrics[f"COV-{tag}"] = m["COV"]
            metrics[f"MMD-{tag}"] = m["MMD"] * scale
            metrics[f"1-NN-{tag}"] = m["1-NN"]
    if "cvp" in wanted:
        metrics["2L-CVP"], metrics["3L-CVP"] = cvp(samples)
    if "kld" in wanted:
        ref_counts = np.array([component_count(v, l) for v, l in reference])
        gen_counts = np.array([component_count(v, l) for v, l in samples])
        metrics["KLD"] = component_kld(ref_counts, gen_counts)
    return metrics, info
