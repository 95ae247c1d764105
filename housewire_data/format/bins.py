"""Coordinate bins: normalized coordinates in [-1, 1] to integer bins and back.

One convention for everything that quantizes: the reference model's
features and decoded samples (``housewire_model.features``), the ABC
wireframes' vertex merging (``housewire_data.abc``), PolyGen's tokens:
bin ``floor((x + 1) / 2 * n_bins)`` clipped to ``0 .. n_bins - 1``, and back
to the bin's centre ``-1 + (b + 0.5) * 2 / n_bins``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["N_BINS", "quantize", "dequantize"]

#: Bins per axis (7 bits, the paper's).
N_BINS = 128


def quantize(x: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """Coordinates to bins.

    Parameters
    ----------
    x : (...) float
        Coordinates in [-1, 1] (outside: clipped to the end bins).
    n_bins : int

    Returns
    -------
    (...) int64
        ``floor((x + 1) / 2 * n_bins)`` in ``0 .. n_bins - 1``.
    """
    b = np.floor((np.asarray(x, np.float64) + 1.0) / 2.0 * n_bins).astype(np.int64)
    return np.clip(b, 0, n_bins - 1)


def dequantize(b: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """Bins to their centres.

    Parameters
    ----------
    b : (...) int
    n_bins : int

    Returns
    -------
    (...) float64
        ``-1 + (b + 0.5) * 2 / n_bins`` in (-1, 1); ``quantize(dequantize(b)) == b``.
    """
    return -1.0 + (np.asarray(b, np.float64) + 0.5) * 2.0 / n_bins
