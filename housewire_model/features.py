"""The autoencoder's inputs, on arrays (no torch): quantized coordinates and
per-segment features, and the segment graph (reference-model-notes.md).

* coordinates in [-1, 1] quantized to 128 bins (bin ``floor((x + 1) / 2 * 128)``,
  clipped to 0..127; bin centres ``-1 + (b + 0.5) / 64``);
* per segment: its 6 endpoint coordinates, length, direction (unit, signed so
  that its first non-zero component is positive), midpoint, and the mean angle
  to its neighbouring segments folded into [0, pi/2];
* the segment graph: segments are nodes, joined (both directions) when they
  share exactly one vertex.
"""

from __future__ import annotations

import numpy as np

from housewire_data.format.bins import N_BINS, dequantize, quantize

# N_BINS, quantize and dequantize are the data package's (housewire_data.format.bins), named here too
__all__ = ["N_BINS", "quantize", "dequantize", "segment_graph", "segment_features"]


def segment_graph(lines: np.ndarray) -> np.ndarray:
    """Pairs of segments sharing exactly one vertex, both directions.

    Parameters
    ----------
    lines : (L, 2) int

    Returns
    -------
    (2, E) int64
        Source and target segment indices, sorted by (source, target).
    """
    lines = np.asarray(lines, np.int64).reshape(-1, 2)
    seg = np.repeat(np.arange(len(lines)), 2)
    vert = lines.ravel()
    order = np.argsort(vert, kind="stable")
    seg, vert = seg[order], vert[order]
    # every ordered pair of the segment ends at each vertex, at once: the entries of a group of k ends
    # (consecutive after the sort) each pair with the k entries of their group
    starts = np.flatnonzero(np.r_[True, vert[1:] != vert[:-1]])
    sizes = np.diff(np.r_[starts, len(vert)])
    k = np.repeat(sizes, sizes)  # each entry's group size
    a = np.repeat(seg, k)
    first = np.repeat(np.repeat(starts, sizes), k)  # the first position of its group
    block = np.repeat(np.cumsum(k) - k, k)  # where each entry's run of pairs begins
    b = seg[first + np.arange(len(a)) - block]
    keep = a != b
    if not keep.any():
        return np.zeros((2, 0), dtype=np.int64)
    n = len(lines)
    code = np.unique(a[keep] * n + b[keep])  # sorted by (source, target), each pair once
    p = np.stack([code // n, code % n], axis=1)
    # segments sharing both vertices are repeats, not neighbours: keep pairs that share exactly one
    shared = (lines[p[:, 0]][:, :, None] == lines[p[:, 1]][:, None, :]).sum(axis=(1, 2))
    return p[shared == 1].T.copy()


def segment_features(vertices: np.ndarray, lines: np.ndarray, n_bins: int = N_BINS) -> dict[str, np.ndarray]:
    """Per-segment features of one house.

    Returns
    -------
    dict
        ``coords (L, 6)`` float64 endpoint coordinates ``(x0, y0, z0, x1, y1, z1)``;
        ``bins (L, 6)`` int64; ``length (L,)``; ``direction (L, 3)``;
        ``midpoint (L, 3)``; ``angle (L,)`` in [0, pi/2]; ``graph (2, E)``.
    """
    v = np.asarray(vertices, np.float64)
    l = np.asarray(lines, np.int64).reshape(-1, 2)
    a, b = v[l[:, 0]], v[l[:, 1]]
    d = b - a
    length = np.linalg.norm(d, axis=1)
    unit = d / np.where(length > 0, length, 1.0)[:, None]
    # sign-normalize: the first non-zero component positive
    nz = np.abs(unit) > 1e-12
    first = np.argmax(nz, axis=1)
    sign = np.sign(unit[np.arange(len(unit)), first])
    sign[sign == 0] = 1.0
    unit = unit * sign[:, None]
    graph = segment_graph(l)
    angle = np.zeros(len(l))
    if graph.shape[1]:
        cos = np.abs(np.sum(unit[graph[0]] * unit[graph[1]], axis=1)).clip(0.0, 1.0)
        theta = np.arccos(cos)
        total = np.bincount(graph[0], weights=theta, minlength=len(l))
        count = np.bincount(graph[0], minlength=len(l))
        angle = np.where(count > 0, total / np.maximum(count, 1), 0.0)
    coords = np.hstack([a, b])
    return {
        "coords": coords,
        "bins": quantize(coords, n_bins),
        "length": length,
        "direction": unit,
        "midpoint": (a + b) / 2,
        "angle": angle,
        "graph": graph,
    }
