"""Normalization of a house before sampling distances: named in every report."""

from __future__ import annotations

import numpy as np

__all__ = ["NORMALIZATIONS", "bbox_transform", "normalize_points"]

NORMALIZATIONS = ("bbox", "none")


def bbox_transform(vertices: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre ``c = (min + max) / 2`` per axis and scale ``s`` = the largest
    half-extent, from the house's vertices.

    Returns
    -------
    center : (3,) float64
    scale : float
    """
    v = np.asarray(vertices, dtype=np.float64)
    lo, hi = v.min(axis=0), v.max(axis=0)
    s = float(np.max((hi - lo) / 2))
    return (lo + hi) / 2, s if s > 0 else 1.0


def normalize_points(points: np.ndarray, vertices: np.ndarray, method: str = "bbox") -> np.ndarray:
    """``(x - c) / s`` with ``bbox``; unchanged with ``none``."""
    if method == "none":
        return np.asarray(points, dtype=np.float64)
    if method == "bbox":
        c, s = bbox_transform(vertices)
        return (np.asarray(points, dtype=np.float64) - c) / s
    raise ValueError(f"unknown normalization {method!r} (known: {', '.join(NORMALIZATIONS)})")
