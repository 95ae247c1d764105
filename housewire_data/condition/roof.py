"""The roof style of a wireframe, from the roof's geometry alone.

Measured on the roof component (semantic code 2), heights ``h`` from its
lowest vertices (the eave) and ``H`` the largest:

* **gable**: a vertex above the eave (``h > 0.1 H``) lies over the eave's
  outline (its horizontal distance to the eave segments is under ``0.5 h``):
  a vertical gable end. On a hip or mansard roof every vertex lies at
  ``h / 0.5 = 2 h`` or more from the eave (the straight skeleton's wavefront
  at height ``h`` keeps that distance from every edge);
* **mansard**: otherwise, the segments at the top (both ends within ``0.1 H``
  of ``H``) close a loop: a flat top cut out of a hip roof. A hip roof's top
  is its straight skeleton's ridge, a tree;
* **hip**: otherwise.

``unknown`` where there is no roof or it has no height.
"""

from __future__ import annotations

import numpy as np

from housewire_data.format.house import SEMANTIC_ROOF, House

__all__ = ["ROOF_UNKNOWN", "classify_roof", "roof_style_of"]

#: What :func:`classify_roof` says of a house without a roof of any height.
ROOF_UNKNOWN = "unknown"

_LEVEL = 0.1  # fraction of the roof height: "at the eave", "at the top"
_GABLE_RATIO = 0.5  # horizontal distance to the eave over height, below which a vertex sits on a gable end


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(P, S) distances from points (P, 2) to segments (S, 2) -> (S, 2)."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.einsum("pij,ij->pi", p[:, None, :] - a[None], d) / np.where(dd > 0, dd, 1.0)
    t = np.clip(t, 0.0, 1.0)
    nearest = a[None] + t[..., None] * d[None]
    return np.linalg.norm(p[:, None, :] - nearest, axis=2)


def _has_cycle(edges: np.ndarray) -> bool:
    if not len(edges):
        return False
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nodes, local = np.unique(edges, return_inverse=True)
    local = local.reshape(-1, 2)
    pairs = np.unique(np.sort(local, axis=1), axis=0)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    n = len(nodes)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    n_comp, _ = connected_components(graph, directed=False)
    return len(pairs) - n + n_comp > 0  # the cycle rank of the graph


def roof_style_of(vertices: np.ndarray, lines: np.ndarray) -> str:
    """The style of one roof wireframe (see the module docstring).

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (R, 2) int
        The roof's segments only.

    Returns
    -------
    str
        One of ``ROOF_STYLES`` ("hip", "gable", "mansard"), or
        :data:`ROOF_UNKNOWN`.
    """
    lines = np.asarray(lines, dtype=np.int64).reshape(-1, 2)
    if not len(lines):
        return ROOF_UNKNOWN
    v = np.asarray(vertices, dtype=np.float64)
    used = np.unique(lines)
    h = v[:, 2] - v[used, 2].min()
    height = float(h[used].max())
    if height <= 0:
        return ROOF_UNKNOWN
    level = _LEVEL * height
    eave = lines[(h[lines] <= level).all(axis=1)]
    eave = eave[np.linalg.norm(v[eave[:, 0], :2] - v[eave[:, 1], :2], axis=1) > 0]
    raised = used[h[used] > level]
    if len(eave) and len(raised):
        dist = _point_segment_distance(v[raised, :2], v[eave[:, 0], :2], v[eave[:, 1], :2]).min(axis=1)
        if np.any(dist < _GABLE_RATIO * h[raised]):
            return "gable"
    top = lines[(h[lines] >= height - level).all(axis=1)]
    return "mansard" if _has_cycle(top) else "hip"


def classify_roof(house: House) -> str:
    """The roof style of a house from its roof segments' geometry (never from
    the stored ``roof_style``).

    Returns
    -------
    str
        One of ``ROOF_STYLES``, or :data:`ROOF_UNKNOWN`.
    """
    return roof_style_of(house.vertices, house.lines[house.semantic == SEMANTIC_ROOF])
