"""Point clouds on a wireframe's segments, uniformly by length.

``random`` (the default, as the reference codes): i.i.d. points, house ``i``
seeded from ``(seed, i)``. ``stratified`` (deterministic): with cumulative
lengths ``C_0 = 0, C_j = l_1 + ... + l_j`` and total ``T``, point ``i`` lies at
arc length ``t_i = (i + 0.5) T / K`` on the segment ``j`` with
``C_{j-1} <= t_i < C_j``, at fraction ``(t_i - C_{j-1}) / l_j`` from its first
to its second vertex. Zero-length segments get no points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SAMPLING_METHODS", "sample_points", "sample_random", "sample_stratified"]

SAMPLING_METHODS = ("random", "stratified")


def _segments(vertices: np.ndarray, lines: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = np.asarray(vertices, dtype=np.float64)[lines[:, 0]]
    b = np.asarray(vertices, dtype=np.float64)[lines[:, 1]]
    return a, b, np.linalg.norm(b - a, axis=1)


def sample_random(vertices: np.ndarray, lines: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """``k`` i.i.d. points uniform by length.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    k : int
    rng : numpy.random.Generator

    Returns
    -------
    (k, 3) float64
    """
    a, b, length = _segments(vertices, lines)
    total = length.sum()
    if total <= 0:
        raise ValueError("the wireframe has zero total length")
    seg = rng.choice(len(length), size=k, p=length / total)
    t = rng.random(k)[:, None]
    return a[seg] + t * (b[seg] - a[seg])


def sample_stratified(vertices: np.ndarray, lines: np.ndarray, k: int) -> np.ndarray:
    """``k`` points at arc lengths ``(i + 0.5) T / k`` along the segments in file order.

    Returns
    -------
    (k, 3) float64
    """
    a, b, length = _segments(vertices, lines)
    cum = np.concatenate([[0.0], np.cumsum(length)])
    total = cum[-1]
    if total <= 0:
        raise ValueError("the wireframe has zero total length")
    t = (np.arange(k) + 0.5) * total / k
    # the segment j (1-based) with C_{j-1} <= t < C_j; zero-length segments are skipped
    j = np.searchsorted(cum, t, side="right") - 1
    j = np.minimum(j, len(length) - 1)
    frac = (t - cum[j]) / length[j]
    return a[j] + frac[:, None] * (b[j] - a[j])


def sample_points(vertices: np.ndarray, lines: np.ndarray, k: int, method: str = "random", seed: int = 0,
                  index: int = 0) -> np.ndarray:
    """Points of one house; ``random`` is seeded from ``(seed, index)``."""
    if method == "random":
        return sample_random(vertices, lines, k, np.random.default_rng([seed, index]))
    if method == "stratified":
        return sample_stratified(vertices, lines, k)
    raise ValueError(f"unknown sampling {method!r} (known: {', '.join(SAMPLING_METHODS)})")
