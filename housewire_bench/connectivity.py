"""The paper's connectivity metrics: 2L-CVP, 3L-CVP and the component-count KLD.

Before counting, vertices with identical coordinates (rounded to 1e-6) are
merged, a vertex counts only if a segment uses it, and zero-length segments
are dropped (a model that writes two fresh vertices per segment is scored on
the graph it means).
"""

from __future__ import annotations

from typing import Iterable

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["merged_lines", "merged_graph", "vertex_degrees", "cvp", "component_count", "component_kld"]


def merged_lines(vertices: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """Segments (L, 2) int64 on vertex ids where vertices with identical coordinates (rounded to
    1e-6) share one id; zero-length segments are kept (both ends the same id)."""
    key = np.round(np.asarray(vertices, np.float64), 6)
    _, inv = np.unique(key, axis=0, return_inverse=True)
    return inv.reshape(-1)[np.asarray(lines, np.int64)]


def merged_graph(vertices: np.ndarray, lines: np.ndarray) -> tuple[int, np.ndarray]:
    """Merge coincident vertices; drop zero-length segments.

    Returns
    -------
    n_vertices : int
        Vertices used by at least one segment, after merging.
    lines : (L', 2) int64
        Segments on the merged, compacted vertex ids.
    """
    l = merged_lines(vertices, lines)
    l = l[l[:, 0] != l[:, 1]]
    used, compact = np.unique(l, return_inverse=True)
    return len(used), compact.reshape(-1, 2)


def vertex_degrees(vertices: np.ndarray, lines: np.ndarray) -> np.ndarray:
    n, l = merged_graph(vertices, lines)
    return np.bincount(l.ravel(), minlength=n)


def cvp(houses: Iterable[tuple[np.ndarray, np.ndarray]]) -> tuple[float, float]:
    """2L-CVP and 3L-CVP in percent: the share of all vertices of all houses
    (pooled) with degree >= 2 and >= 3."""
    degs = [vertex_degrees(v, l) for v, l in houses]
    d = np.concatenate(degs) if degs else np.zeros(0)
    if not len(d):
        return 0.0, 0.0
    return 100.0 * float(np.mean(d >= 2)), 100.0 * float(np.mean(d >= 3))


def component_count(vertices: np.ndarray, lines: np.ndarray) -> int:
    n, l = merged_graph(vertices, lines)
    if n == 0:
        return 0
    g = coo_matrix((np.ones(len(l)), (l[:, 0], l[:, 1])), shape=(n, n))
    return int(connected_components(g, directed=False)[0])


def component_kld(reference_counts: np.ndarray, sample_counts: np.ndarray, eps: float = 1e-6) -> float:
    """KL(p || q') of component-count distributions, natural log.

    p over the references, q over the samples, on the union of counts seen in
    either; ``q' = (q + eps) / (1 + eps * n_bins)``; the sum runs over p > 0.
    """
    bins = np.union1d(reference_counts, sample_counts)
    p = np.array([np.mean(reference_counts == b) for b in bins])
    q = np.array([np.mean(sample_counts == b) for b in bins])
    q = (q + eps) / (1 + eps * len(bins))
    m = p > 0
    return float(np.sum(p[m] * np.log(p[m] / q[m])))
