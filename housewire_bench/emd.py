"""Earth Mover's distance, exact.

The optimal one-to-one matching between two equal-size point sets, reported
as the mean Euclidean distance of matched pairs (W1; reports multiply it by
10^2). Solved exactly by POT's network simplex (``ot.emd2``), not by the
approximations of the reference codes (Fan et al.'s approxmatch has no error
bound and runs 20-25 % above the exact value).
"""

from __future__ import annotations

import numpy as np

__all__ = ["emd_exact", "emd_assignment"]


def emd_exact(x: np.ndarray, y: np.ndarray) -> float:
    """Exact W1 between equal-size clouds with uniform weights.

    Parameters
    ----------
    x, y : (N, 3) float64

    Returns
    -------
    float
        The mean Euclidean distance of the optimal matching.
    """
    import ot

    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if x.shape != y.shape:
        raise ValueError(f"EMD needs equal-size clouds, got {x.shape} and {y.shape}")
    n = len(x)
    w = np.full(n, 1.0 / n)
    cost = ot.dist(x, y, metric="euclidean")
    return float(ot.emd2(w, w, cost, numItermax=max(100_000, 50 * n * n)))


def emd_assignment(x: np.ndarray, y: np.ndarray) -> float:
    """The same W1 by the Hungarian method (scipy): slower, an independent check."""
    from scipy.optimize import linear_sum_assignment
    from scipy.spatial.distance import cdist

    cost = cdist(np.asarray(x, np.float64), np.asarray(y, np.float64))
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].mean())
