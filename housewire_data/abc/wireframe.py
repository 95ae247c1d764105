"""An ABC model's features to its planar wireframe: the pure core of the ABC build.

The paper's "planar shapes": every surface a plane and every sharp feature
curve a line. The wireframe is those curves, each from its first to its last
vertex (by curve parameter), normalized to [-1, 1] by the bounding box's
largest half-extent, quantized to 128 bins per axis, with vertices that share
a bin merged and the segments that become degenerate or repeated dropped.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from housewire_data.format.bins import N_BINS, dequantize, quantize
from housewire_data.format.components import vertex_components
from housewire_data.format.errors import FormatError
from housewire_data.format.house import SEMANTIC_CAD, House
from housewire_data.format.order import zyx_order

# N_BINS, quantize and dequantize are those of housewire_data.format.bins, named here too
__all__ = [
    "N_BINS",
    "cad_house",
    "curve_ends",
    "dequantize",
    "merge_quantized",
    "normalize",
    "planar_rejection",
    "quantize",
]


def planar_rejection(features: Mapping[str, Any]) -> str | None:
    """Why a model is not planar, or None.

    Parameters
    ----------
    features : dict
        The feature file: ``surfaces`` and ``curves``, lists of dicts with a ``type``.

    Returns
    -------
    str or None
        ``"curved surface: ..."`` when a surface is not a ``Plane``,
        ``"non-line curve: ..."`` when a sharp curve is not a ``Line``.
    """
    curved = sorted({str(s.get("type")) for s in features["surfaces"]} - {"Plane"})
    if curved:
        n = sum(str(s.get("type")) != "Plane" for s in features["surfaces"])
        return f"curved surface: {n} of {len(features['surfaces'])} surfaces are {', '.join(curved)}"
    bent = sorted({str(c.get("type")) for c in features["curves"] if c.get("sharp")} - {"Line"})
    if bent:
        n = sum(str(c.get("type")) != "Line" for c in features["curves"] if c.get("sharp"))
        return f"non-line curve: {n} sharp curves are {', '.join(bent)}"
    return None


def curve_ends(curves: list[Mapping[str, Any]], n_vertices: int) -> np.ndarray:
    """The end vertices of every sharp curve.

    A curve's ends are the vertices of its smallest and largest
    ``vert_parameters`` (the first and last of ``vert_indices`` without them).

    Parameters
    ----------
    curves : list of dict
        ``sharp``, ``vert_indices`` and optionally ``vert_parameters`` (lists or arrays).
    n_vertices : int
        Vertices of the mesh the indices point into.

    Returns
    -------
    (S, 2) int64
        Mesh vertex indices, one row per sharp curve.

    Raises
    ------
    FormatError
        A curve with fewer than two vertices, an index outside ``[0, n_vertices)``,
        or parameters that do not match its vertices.
    """
    ends = []
    for k, c in enumerate(curves):
        if not c.get("sharp"):
            continue
        idx = c.get("vert_indices")
        listed = isinstance(idx, (list, np.ndarray))
        if not listed or len(idx) < 2:
            raise FormatError(f"curve {k} has {len(idx) if listed else 'no'} vertex indices, expected 2 or more")
        try:
            idx = np.asarray(idx, dtype=np.int64)
        except (TypeError, ValueError):
            raise FormatError(f"curve {k}: vert_indices are not integers") from None
        if idx.ndim != 1 or idx.min() < 0 or idx.max() >= n_vertices:
            raise FormatError(f"curve {k}: vertex index {int(idx.max() if idx.max() >= n_vertices else idx.min())} "
                              f"outside [0, {n_vertices}) of the mesh")
        par = c.get("vert_parameters")
        if par is not None:
            try:
                par = np.asarray(par, dtype=np.float64)
            except (TypeError, ValueError):
                raise FormatError(f"curve {k}: vert_parameters are not numbers") from None
            if par.shape != idx.shape:
                raise FormatError(f"curve {k}: {par.size} vert_parameters for {idx.size} vert_indices")
            ends.append((idx[int(np.argmin(par))], idx[int(np.argmax(par))]))
        else:
            ends.append((idx[0], idx[-1]))
    return np.array(ends, dtype=np.int64).reshape(-1, 2)


def normalize(points: np.ndarray) -> np.ndarray:
    """Points centred on their bounding box and scaled by its largest half-extent into [-1, 1].

    Parameters
    ----------
    points : (N, 3) float

    Returns
    -------
    (N, 3) float64

    Raises
    ------
    FormatError
        All points coincide (nothing to scale).
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    half = float((hi - lo).max()) / 2.0
    if not half > 0.0:
        raise FormatError("the wireframe has zero extent")
    return np.clip((points - (lo + hi) / 2.0) / half, -1.0, 1.0)


def merge_quantized(points: np.ndarray, segments: np.ndarray, n_bins: int = N_BINS) -> tuple[np.ndarray, np.ndarray]:
    """Quantize, merge the vertices that share a bin, drop degenerate and repeated segments.

    Parameters
    ----------
    points : (N, 3) float
        Normalized coordinates in [-1, 1].
    segments : (S, 2) int
        Indices into ``points``.

    Returns
    -------
    vertices : (V, 3) float64
        Bin centres of the vertices some kept segment uses, sorted by their bins (x, y, z).
    lines : (L, 2) int64
        Distinct segments, lower index first, sorted.
    """
    bins = quantize(points, n_bins)
    cells, inverse = np.unique(bins, axis=0, return_inverse=True)
    lines = np.sort(inverse.reshape(-1)[segments], axis=1)
    lines = np.unique(lines[lines[:, 0] != lines[:, 1]], axis=0).reshape(-1, 2)
    used = np.unique(lines)
    remap = np.full(len(cells), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return dequantize(cells[used], n_bins), remap[lines]


def cad_house(vertices: np.ndarray, lines: np.ndarray, source: int = -1) -> House:
    """A CAD wireframe as a house in the z-y-x order: every segment ``SEMANTIC_CAD``,
    one component per connected piece, ``room_type`` -1.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    source : int
        The ABC model id.
    """
    labels = vertex_components(len(vertices), lines)
    _, component = np.unique(labels[lines[:, 0]], return_inverse=True)
    n = int(component.max()) + 1 if len(lines) else 0
    house = House.make(vertices, lines, np.full(len(lines), SEMANTIC_CAD), component.reshape(-1), np.full(n, -1), source)
    return zyx_order(house)
