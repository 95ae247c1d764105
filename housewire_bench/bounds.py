"""Cheap lower bounds on CD and EMD, so nearest-neighbour searches can skip
exact evaluations that cannot change a minimum.

Both bounds hold exactly (up to a relative safety margin for rounding):

* **CD, voxel distance fields.** All clouds share one grid of voxels with
  half-diagonal ``delta``. For a point ``x`` in the voxel of centre ``c``,
  ``d(x, Y) >= d(c, Y) - delta``; so
  ``CD(X, Y) >= sum_v w_X(v) max(0, F_Y(v) - delta)^2 + (the same, X and Y swapped)``
  with ``w_X(v)`` the share of X's points in voxel ``v`` and ``F_Y`` the exact
  distance from each voxel centre to Y (one k-d tree query per voxel, once per shape).
* **EMD, 1-D projections.** Projection onto a unit vector is 1-Lipschitz,
  so W1 of the projections (exact by sorting) is at most W1 of the clouds
  (13 directions: the axes and the face and body diagonals). (The dual bound
  ``W1 >= mean_y d(y, X)`` was tried and never beat the projections on houses.)
  Cheap (every pair at once) but loose: about 60 % of the exact value.
* **EMD, a dual certificate from a coarse problem.** Kantorovich duality:
  for any ``f`` on X's points and ``g`` on Y's with ``f(x) + g(y) <= |x - y|``,
  ``W1 >= mean f + mean g``. Each cloud is clustered once into voxel cells
  (centroids weighted by their share of points); the exact transport between
  the two clusterings (POT, about a hundred points a side) gives cluster
  potentials ``u``; ``f = u`` of each point's cluster, then two c-transforms
  on the full cost matrix (``g(y) = min_x |x - y| - f(x)``, then
  ``f(x) = min_y |x - y| - g(y)``) make the pair feasible, so the bound holds
  whatever the coarse problem's accuracy. On synthetic houses at 1024 points,
  with 8 cells across (about 130 clusters a house): about 7 ms a pair and
  92 % of the exact value; with 20 cells (about 400 clusters): about 20 ms
  and 97 %. An exact EMD takes about 200 ms.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

__all__ = ["SAFETY", "VoxelCDBound", "ProjectionEMDBound", "voxel_clusters", "emd_dual_bound", "DualEMDBound"]

#: Bounds are shrunk by this relative margin so floating-point rounding never
#: lets a bound exceed the exact value it bounds.
SAFETY = 1e-9


def _extent(clouds: Sequence[np.ndarray]) -> tuple[np.ndarray, float]:
    """The clouds' common lower corner (3,) and largest side (1 where they are empty or a point)."""
    if not len(clouds):
        return np.zeros(3), 1.0
    lo = np.min([c.reshape(-1, 3).min(axis=0) for c in clouds], axis=0)
    hi = np.max([c.reshape(-1, 3).max(axis=0) for c in clouds], axis=0)
    return lo, float(np.max(hi - lo)) or 1.0


class VoxelCDBound:
    """Lower bounds on CD between every pair of a set of clouds.

    Parameters
    ----------
    clouds : sequence of (K, 3) float64
    trees : sequence of cKDTree, one per cloud
    grid : int, optional
        Voxels per axis. The default is as fine as 1 GB of fields allows, up
        to 36 (finer fields prune more pairs; measured at 2048 points, 96
        houses: 58, 41 and 29 exact pairs per search at 20, 28 and 36).
    """

    def __init__(self, clouds: Sequence[np.ndarray], trees: Sequence[cKDTree], grid: int | None = None,
                 memory: float = 1e9):
        if grid is None:
            grid = int(max(12, min(36, (memory / 8 / max(len(clouds), 1)) ** (1 / 3))))
        lo, span = _extent(clouds)
        lo = lo - 1e-6 * span
        size = span * (1 + 2e-6) / grid
        self.lo, self.size, self.grid = lo, size, grid
        self.delta = 0.5 * size * np.sqrt(3.0)
        axis = lo[None, :] + (np.arange(grid)[:, None] + 0.5) * size
        cx, cy, cz = np.meshgrid(axis[:, 0], axis[:, 1], axis[:, 2], indexing="ij")
        centers = np.column_stack([cx.ravel(), cy.ravel(), cz.ravel()])
        n, g3 = len(clouds), grid**3
        self.F = np.empty((n, g3), dtype=np.float64)
        rows, cols, vals = [], [], []
        for i, (c, t) in enumerate(zip(clouds, trees)):
            d, _ = t.query(centers, k=1, workers=-1)
            self.F[i] = np.maximum(0.0, d - self.delta) ** 2
            idx = np.clip(((c - lo) / size).astype(np.int64), 0, grid - 1)
            flat = (idx[:, 0] * grid + idx[:, 1]) * grid + idx[:, 2]
            v, cnt = np.unique(flat, return_counts=True)
            rows.append(np.full(len(v), i))
            cols.append(v)
            vals.append(cnt / len(c))
        self.W = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, g3))

    def row(self, i: int) -> np.ndarray:
        """Lower bounds on CD(cloud i, cloud j) for every j.

        Returns
        -------
        (N,) float64
        """
        lo, hi = self.W.indptr[i], self.W.indptr[i + 1]
        occ, w = self.W.indices[lo:hi], self.W.data[lo:hi]
        lb = self.F[:, occ] @ w + self.W @ self.F[i]
        return lb * (1 - SAFETY)


class ProjectionEMDBound:
    """Lower bounds on exact W1 between every pair of equal-size clouds."""

    DIRECTIONS = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1],
                           [0, 1, 1], [0, 1, -1], [1, 1, 1], [1, 1, -1], [1, -1, 1], [-1, 1, 1]], float)

    #: Quantile bins kept per direction: W1 in 1-D is the mean gap between the
    #: sorted values; the gap between the means of ``K / QUANTILES`` consecutive
    #: values is no larger (triangle inequality), so the bound stays valid, and on
    #: houses at 1024 points 128 bins give the same pruning as all of them at an
    #: eighth of the cost.
    QUANTILES = 128

    def __init__(self, clouds: Sequence[np.ndarray]):
        dirs = self.DIRECTIONS / np.linalg.norm(self.DIRECTIONS, axis=1, keepdims=True)
        S = np.stack([np.sort(c @ dirs.T, axis=0) for c in clouds])  # (N, K, D)
        k = S.shape[1]
        if k > self.QUANTILES and k % self.QUANTILES == 0:
            S = S.reshape(len(S), self.QUANTILES, k // self.QUANTILES, -1).mean(axis=2)
        self.S = S

    def row(self, i: int) -> np.ndarray:
        """Lower bounds on W1(cloud i, cloud j) for every j.

        Returns
        -------
        (N,) float64
        """
        return np.abs(self.S - self.S[i][None]).mean(axis=1).max(axis=1) * (1 - SAFETY)


def voxel_clusters(points: np.ndarray, size: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points grouped by the cube of side ``size`` they fall in.

    Parameters
    ----------
    points : (K, 3) float64
    size : float

    Returns
    -------
    labels : (K,) int64
        Each point's cluster.
    centroids : (C, 3) float64
        The mean of each cluster's points.
    weights : (C,) float64
        Each cluster's share of the points (summing to 1).
    """
    key = np.floor(points / size).astype(np.int64)
    _, labels = np.unique(key, axis=0, return_inverse=True)
    labels = labels.reshape(-1)
    counts = np.bincount(labels)
    cent = np.zeros((len(counts), 3))
    np.add.at(cent, labels, points)
    return labels, cent / counts[:, None], counts / len(points)


def emd_dual_bound(x: np.ndarray, y: np.ndarray, clusters_x: tuple, clusters_y: tuple) -> float:
    """A lower bound on exact W1 between equal-size clouds, from a feasible dual.

    Parameters
    ----------
    x, y : (K, 3) float64
    clusters_x, clusters_y : tuple
        :func:`voxel_clusters` of each cloud.

    Returns
    -------
    float
        ``mean f + mean g`` for potentials with ``f(x) + g(y) <= |x - y|``
        for every pair of points (see the module docstring), shrunk by the
        rounding margin.
    """
    import ot
    from scipy.spatial.distance import cdist

    lx, cx, wx = clusters_x
    _, cy, wy = clusters_y
    _, log = ot.emd(wx, wy, cdist(cx, cy), log=True)
    f = log["u"][lx]
    m = cdist(x, y)
    m -= f[:, None]
    g = m.min(axis=0)  # g(y) = min_x |x - y| - f(x)
    m -= g[None, :]
    f = m.min(axis=1) + f  # f(x) = min_y |x - y| - g(y)
    return float(f.mean() + g.mean()) * (1 - SAFETY) - 1e-12


class DualEMDBound:
    """Dual lower bounds on exact W1 for chosen pairs of a set of clouds.

    Parameters
    ----------
    clouds : sequence of (K, 3) float64
    cells : int, optional
        Voxel cells across the clouds' common extent (10: cubes of side 0.2 for
        houses in [-1, 1], about 170 clusters a house at 1024 points; finer is
        tighter and slower).
    """

    def __init__(self, clouds: Sequence[np.ndarray], cells: int = 10):
        self.size = _extent(clouds)[1] / cells
        self.clouds = clouds
        self.clusters = [voxel_clusters(c, self.size) for c in clouds]

    def pair(self, i: int, j: int) -> float:
        """The bound on W1(cloud i, cloud j)."""
        return emd_dual_bound(self.clouds[i], self.clouds[j], self.clusters[i], self.clusters[j])
