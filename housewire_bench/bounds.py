"""Cheap lower bounds on CD and EMD, so nearest-neighbour searches can skip
exact evaluations that cannot change a minimum.

Both bounds hold exactly (up to a relative safety margin for rounding):

* **CD, voxel distance fields.** All clouds share one grid of voxels. For a
  point ``x`` at distance ``r_x`` from the centre ``c`` of its voxel,
  ``d(x, Y) >= d(c, Y) - r_x``; squared and summed per voxel this needs only
  each voxel's point count and offset moments, and ``D_Y(c)``, the exact
  distance from each voxel centre to Y (one k-d tree query per voxel, once
  per shape); see :class:`VoxelCDBound`.
* **EMD, 1-D projections.** For unit directions ``d_k`` and weights
  ``a_k >= 0`` whose zonotope radius is at most 1 (``sum_k a_k |d_k . v| <= |v|``),
  ``W1 >= sum_k a_k W1_k`` with ``W1_k`` the W1 of the projections on ``d_k``
  (exact by sorting); see :class:`ProjectionEMDBound`. Cheap (every pair at
  once): about 64 % of the exact value on close pairs of houses. (The dual
  bound ``W1 >= mean_y d(y, X)``, random directions, radial and other 1-D maps
  were tried and never beat the projections.)
* **EMD, a dual certificate from a coarse problem.** Kantorovich duality:
  for any ``f`` on X's points and ``g`` on Y's with ``f(x) + g(y) <= |x - y|``,
  ``W1 >= mean f + mean g``. Each cloud is clustered once into voxel cells
  (centroids weighted by their share of points); the exact transport between
  the two clusterings (POT, about a hundred points a side) gives cluster
  potentials ``u``; ``f = u`` of each point's cluster, then two exact
  c-transforms over every pair of points (``g(y) = min_x |x - y| - f(x)``,
  then ``f(x) = min_y |x - y| - g(y)``; :mod:`.ctransform`, pruned by the
  clusters) make the pair feasible, so the bound holds whatever the coarse
  problem's accuracy. On synthetic houses at 1024 points, with 8 cells across
  (about 130 clusters a house): about 3 ms a pair and 92 % of the exact
  value; with 20 cells (about 400 clusters): about 19 ms (16 of them in the
  coarse transport) and 97 %. An exact EMD takes about 50 ms from the finer
  certificate's potentials (:mod:`.emd`).
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["SAFETY", "VoxelCDBound", "zonotope_radius", "ProjectionEMDBound", "Clusters", "voxel_clusters",
           "emd_dual_potentials", "emd_dual_bound", "DualEMDBound"]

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

    All clouds share one grid of voxels. For a point ``x`` at distance ``r_x``
    from the centre ``c`` of its voxel, ``d(x, Y) >= d(c, Y) - r_x``; summed over
    the points of each voxel, with the voxel's largest offset ``r_max``::

        sum_x d(x, Y)^2 >= n D^2 - 2 D sum_x r_x + sum_x r_x^2   where D = d(c, Y) >= r_max

    (and ``>= 0`` where ``D < r_max``), so per cloud only the voxels' point
    counts and offset moments are kept, and per shape the exact distance from
    every voxel centre to it (one k-d tree query per voxel, once per shape).

    Parameters
    ----------
    clouds : sequence of (K, 3) float64
    trees : sequence of cKDTree, one per cloud
    grid : int, optional
        Voxels per axis. The default is as fine as 1 GB of fields allows, up
        to 36 (finer fields prune more pairs).
    """

    def __init__(self, clouds: Sequence[np.ndarray], trees: Sequence[cKDTree], grid: int | None = None,
                 memory: float = 1e9):
        if grid is None:
            grid = int(max(12, min(36, (memory / 8 / max(len(clouds), 1)) ** (1 / 3))))
        lo, span = _extent(clouds)
        lo = lo - 1e-6 * span
        size = span * (1 + 2e-6) / grid
        self.lo, self.size, self.grid = lo, size, grid
        axis = lo[None, :] + (np.arange(grid)[:, None] + 0.5) * size
        cx, cy, cz = np.meshgrid(axis[:, 0], axis[:, 1], axis[:, 2], indexing="ij")
        centers = np.column_stack([cx.ravel(), cy.ravel(), cz.ravel()])
        n = len(clouds)
        flats, offsets = [], []
        for c in clouds:
            idx = np.clip(((c - lo) / size).astype(np.int64), 0, grid - 1)
            flat = (idx[:, 0] * grid + idx[:, 1]) * grid + idx[:, 2]
            flats.append(flat)
            offsets.append(np.linalg.norm(c - centers[flat], axis=1))
        # only voxels some cloud occupies are ever read (about a third of them for houses)
        used = np.unique(np.concatenate(flats)) if n else np.zeros(0, np.int64)
        self.D = np.empty((n, len(used)), dtype=np.float64)  # distance from each used voxel centre to each cloud
        cols, moments = [], []
        indptr = [0]
        for i, (c, t, flat, r) in enumerate(zip(clouds, trees, flats, offsets)):
            self.D[i], _ = t.query(centers[used], k=1, workers=-1)
            v, inv = np.unique(np.searchsorted(used, flat), return_inverse=True)
            inv = inv.reshape(-1)
            m = np.zeros((len(v), 4))  # share of points, mean offset, mean squared offset (per cloud point), largest offset
            np.add.at(m[:, 0], inv, 1.0 / len(c))
            np.add.at(m[:, 1], inv, r / len(c))
            np.add.at(m[:, 2], inv, r * r / len(c))
            np.maximum.at(m[:, 3], inv, r)
            cols.append(v)
            moments.append(m)
            indptr.append(indptr[-1] + len(v))
        self.cols = np.concatenate(cols).astype(np.int64)  # occupied voxels (columns of D), cloud by cloud
        self.M = np.concatenate(moments)  # (nnz, 4)
        self.indptr = np.array(indptr, dtype=np.int64)

    def row(self, i: int) -> np.ndarray:
        """Lower bounds on CD(cloud i, cloud j) for every j.

        Returns
        -------
        (N,) float64
        """
        from .voxelsums import cd_bound_row

        return cd_bound_row(self.D, self.cols, self.M, self.indptr, i) * (1 - SAFETY)


def _sphere(n: int) -> np.ndarray:
    """``n`` nearly uniform unit vectors on the upper hemisphere (a Fibonacci lattice), (n, 3)."""
    k = np.arange(n) + 0.5
    z = k / n
    phi = np.pi * (1 + 5**0.5) * k
    r = np.sqrt(1 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def zonotope_radius(dirs: np.ndarray, weights: np.ndarray) -> float | np.ndarray:
    """The largest value of ``sum_k weights[k] |dirs[k] . v|`` over unit vectors ``v``, exactly.

    It is the farthest point of the zonotope ``sum_k weights[k] [-dirs[k], dirs[k]]``,
    a vertex ``sum_k s_k weights[k] dirs[k]`` for some signs ``s``; every sign vector
    gives a point of the zonotope, so the largest norm over all ``2^(D-1)`` of them
    (``s`` and ``-s`` give the same norm) is the radius.

    Parameters
    ----------
    dirs : (D, 3) float64
        Unit vectors (D up to about 20).
    weights : (D,) or (D, M) float64
        Non-negative weights, one column per weighting.

    Returns
    -------
    float, or (M,) float64
    """
    d = len(dirs)
    signs = 1 - 2 * ((np.arange(1 << (d - 1))[:, None] >> np.arange(d)[None, :]) & 1)  # (2^(D-1), D)
    w = np.asarray(weights, np.float64).reshape(d, -1)
    r = np.zeros(w.shape[1])
    for m in range(w.shape[1]):
        r[m] = np.linalg.norm((signs * w[:, m]) @ dirs, axis=1).max()
    return float(r[0]) if np.ndim(weights) == 1 else r


class ProjectionEMDBound:
    """Lower bounds on exact W1 between every pair of equal-size clouds, from 1-D projections.

    For unit directions ``d_k`` and weights ``a_k >= 0`` with
    ``sum_k a_k |d_k . v| <= |v|`` for every ``v`` (:func:`zonotope_radius` at most 1),
    any coupling pays ``E|x - y| >= sum_k a_k E|d_k . (x - y)|``, so
    ``W1 >= sum_k a_k W1_k`` with ``W1_k`` the (sorted, exact) W1 of the clouds'
    projections on ``d_k``. One direction alone (``a = e_k``) is the classic
    sliced bound; combined weights also count the part of the transport across
    ``d_k``. The weightings are the identity plus one linear program's optimum
    for each of ``family`` close pairs of the clouds themselves (scaled to
    radius 1 exactly), and each pair takes its best. On houses at 1024 points
    the combined bound reaches a median of 64 % of the exact value on close pairs,
    against 48 % for the best single direction.

    Parameters
    ----------
    clouds : sequence of (K, 3) float64
    family : int, optional
        Close pairs whose optimal weighting joins the family (0: single
        directions only).
    """

    DIRECTIONS = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1],
                           [0, 1, 1], [0, 1, -1], [1, 1, 1], [1, 1, -1], [1, -1, 1], [-1, 1, 1]], float)

    #: Quantile bins kept per direction: W1 in 1-D is the mean gap between the
    #: sorted values; the gap between the means of ``K / QUANTILES`` consecutive
    #: values is no larger (triangle inequality), so the bound stays valid, and on
    #: houses at 1024 points 128 bins give the same pruning as all of them at an
    #: eighth of the cost.
    QUANTILES = 128

    def __init__(self, clouds: Sequence[np.ndarray], family: int = 64):
        self.dirs = dirs = self.DIRECTIONS / np.linalg.norm(self.DIRECTIONS, axis=1, keepdims=True)
        S = np.stack([np.sort(c @ dirs.T, axis=0) for c in clouds])  # (N, K, D)
        k = S.shape[1]
        if k > self.QUANTILES and k % self.QUANTILES == 0:
            S = S.reshape(len(S), self.QUANTILES, k // self.QUANTILES, -1).mean(axis=2)
        self.S = S
        self.weights = np.hstack([np.eye(len(dirs)), self._family(family)])  # (D, M), columns of radius 1

    def _w1(self, i: int) -> np.ndarray:
        """The per-direction 1-D W1 bounds between cloud i and every cloud, (N, D)."""
        return np.abs(self.S - self.S[i][None]).mean(axis=1)

    def _family(self, m: int) -> np.ndarray:
        """Weightings that are best for ``m`` close pairs (evenly spaced clouds and their
        nearest by the single-direction bound), each scaled to radius 1, (D, <= m)."""
        from scipy.optimize import linprog

        n = len(self.S)
        if n < 2 or m < 1:
            return np.zeros((len(self.dirs), 0))
        # sum_k a_k |d_k . v| <= 1 on a lattice of v; the exact radius then rescales
        A = np.abs(_sphere(500) @ self.dirs.T)
        cols = []
        for u in np.unique(np.linspace(0, n - 1, min(m, n)).round().astype(int)):
            w = self._w1(u)
            single = w.max(axis=1)
            single[u] = np.inf
            wj = w[int(np.argmin(single))]
            if not np.any(wj > 0):
                continue
            res = linprog(-wj, A_ub=A, b_ub=np.ones(len(A)), bounds=(0, None), method="highs")
            if res.status == 0 and np.any(res.x > 0):
                cols.append(np.maximum(res.x, 0.0))  # the radius argument needs a >= 0
        if not cols:
            return np.zeros((len(self.dirs), 0))
        a = np.array(cols).T
        return a / zonotope_radius(self.dirs, a)[None, :]

    def row(self, i: int) -> np.ndarray:
        """Lower bounds on W1(cloud i, cloud j) for every j.

        Returns
        -------
        (N,) float64
        """
        return (self._w1(i) @ self.weights).max(axis=1) * (1 - SAFETY)


class Clusters(NamedTuple):
    """A cloud grouped into clusters, its points sorted by cluster (see :func:`voxel_clusters`)."""

    points: np.ndarray  # (K, 3) float64, cluster c is points[offsets[c]:offsets[c + 1]]
    order: np.ndarray  # (K,) int64, points = the cloud[order]
    labels: np.ndarray  # (K,) int64, the cluster of each sorted point
    offsets: np.ndarray  # (C + 1,) int64
    centroids: np.ndarray  # (C, 3) float64, the mean of each cluster's points
    weights: np.ndarray  # (C,) float64, each cluster's share of the points (summing to 1)
    radii: np.ndarray  # (C,) float64, at least each cluster's largest distance to its centroid


def voxel_clusters(points: np.ndarray, size: float) -> Clusters:
    """Points grouped by the cube of side ``size`` they fall in.

    Parameters
    ----------
    points : (K, 3) float64
    size : float

    Returns
    -------
    Clusters
    """
    key = np.floor(points / size).astype(np.int64)
    _, labels = np.unique(key, axis=0, return_inverse=True)
    labels = labels.reshape(-1)
    order = np.argsort(labels, kind="stable")
    counts = np.bincount(labels)
    cent = np.zeros((len(counts), 3))
    np.add.at(cent, labels, points)
    cent /= counts[:, None]
    pts, lab = points[order], labels[order]
    dist = np.linalg.norm(pts - cent[lab], axis=1)
    radii = np.zeros(len(counts))
    np.maximum.at(radii, lab, dist)
    # widened by a rounding margin, so the c-transform's pruning never skips a true minimum
    radii = radii * (1 + 1e-12) + 1e-15
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return Clusters(np.ascontiguousarray(pts), order, lab, offsets, cent, counts / len(points), radii)


def emd_dual_potentials(x: Clusters, y: Clusters) -> tuple[float, np.ndarray]:
    """A lower bound on exact W1 between equal-size clouds, from a feasible dual, and its
    potentials on the second cloud.

    Parameters
    ----------
    x, y : Clusters
        :func:`voxel_clusters` of each cloud.

    Returns
    -------
    bound : float
        ``mean f + mean g`` for potentials with ``f(x) + g(y) <= |x - y|``
        for every pair of points (see the module docstring), shrunk by the
        rounding margin.
    g : (K,) float64
        ``g`` at each point of the second cloud, in the cloud's own order (a warm
        start for the exact matching, ``assignment.min_cost_matching``).
    """
    import ot
    from scipy.spatial.distance import cdist

    from .ctransform import c_transform

    _, log = ot.emd(x.weights, y.weights, cdist(x.centroids, y.centroids), log=True)
    f = log["u"][x.labels]
    g = c_transform(x.points, x.offsets, x.centroids, x.radii, f, y.points)  # g(y) = min_x |x - y| - f(x)
    f = c_transform(y.points, y.offsets, y.centroids, y.radii, g, x.points)  # f(x) = min_y |x - y| - g(y)
    g_own = np.empty_like(g)
    g_own[y.order] = g
    return float(f.mean() + g.mean()) * (1 - SAFETY) - 1e-12, g_own


def emd_dual_bound(x: Clusters, y: Clusters) -> float:
    """The bound of :func:`emd_dual_potentials` alone."""
    return emd_dual_potentials(x, y)[0]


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
        self.clusters = [voxel_clusters(c, self.size) for c in clouds]
        if self.clusters:  # compile (or load) the c-transform now, before any worker forks
            emd_dual_bound(self.clusters[0], self.clusters[0])

    def pair(self, i: int, j: int) -> float:
        """The bound on W1(cloud i, cloud j)."""
        return emd_dual_bound(self.clusters[i], self.clusters[j])

    def pair_and_potentials(self, i: int, j: int) -> tuple[float, np.ndarray]:
        """The bound on W1(cloud i, cloud j) and its potentials on cloud j, (K,)
        (see :func:`emd_dual_potentials`)."""
        return emd_dual_potentials(self.clusters[i], self.clusters[j])

    def potentials(self, i: int, j: int) -> np.ndarray:
        """The certificate's potentials on cloud j, (K,)."""
        return self.pair_and_potentials(i, j)[1]
