"""Chamfer distance, exact, as PointFlow, PVD and LION compute it.

``CD(X, Y) = mean_x min_y |x - y|^2 + mean_y min_x |x - y|^2``: squared
Euclidean, mean per direction, both directions summed, no 1/2, no square root.
Reports multiply it by 10^3.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["chamfer_distance", "chamfer_trees", "chamfer_bruteforce_torch"]


def chamfer_trees(x: np.ndarray, y: np.ndarray, tx: cKDTree | None = None, ty: cKDTree | None = None) -> float:
    """CD of two clouds, with their k-d trees when already built (once per shape).

    Parameters
    ----------
    x : (N, 3) float64
    y : (M, 3) float64
    tx, ty : scipy.spatial.cKDTree, optional
    """
    tx = tx if tx is not None else cKDTree(x)
    ty = ty if ty is not None else cKDTree(y)
    dxy, _ = ty.query(x, k=1)
    dyx, _ = tx.query(y, k=1)
    return float(np.mean(dxy * dxy) + np.mean(dyx * dyx))


def chamfer_distance(x: np.ndarray, y: np.ndarray) -> float:
    """CD of two clouds (squared distances, mean per direction, summed)."""
    return chamfer_trees(np.asarray(x, np.float64), np.asarray(y, np.float64))


def chamfer_bruteforce_torch(x, y, device: str = "cpu", dtype=None):
    """CD of a batch of pairs by brute force in torch (the field's way; ``--device cuda``).

    Parameters
    ----------
    x : (B, N, 3) array or tensor
    y : (B, M, 3) array or tensor
    dtype : torch dtype, default float64 (so CPU and GPU agree with the k-d tree)

    Returns
    -------
    (B,) numpy float64
    """
    import torch

    dtype = dtype or torch.float64
    x = torch.as_tensor(np.asarray(x), dtype=dtype, device=device)
    y = torch.as_tensor(np.asarray(y), dtype=dtype, device=device)
    xx = (x * x).sum(-1, keepdim=True)
    yy = (y * y).sum(-1).unsqueeze(1)
    d = (xx + yy - 2 * x @ y.transpose(1, 2)).clamp_min_(0)
    return (d.min(2).values.mean(1) + d.min(1).values.mean(1)).cpu().numpy().astype(np.float64)
