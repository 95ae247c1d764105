"""Where generated houses go wrong, part by part: dangling vertices, short roofs, rooms outside
their exterior.

Diagnostics beside the paper's metrics, not part of its protocol (no published
numbers to compare with): they say *what* keeps samples apart from real houses
where COV and 1-NN only say *that* they are apart. On built houses every share is 0
(tested). ``benchmarks/faults.py`` prints them for a samples folder and a reference.

- **Dangling**: a vertex used by a single segment, counted per part (exterior
  walls, room walls, roof) among the vertices that part's segments use.
  Vertices with identical coordinates (rounded to 1e-6) are one vertex
  (:func:`.connectivity.merged_lines`, as for CVP).
- **Off-axis walls**: an exterior or room wall segment along which more than
  one coordinate changes (RPLAN's walls run along x, along y, or straight
  up): a wall a person sees bent or slanted. Zero-length segments do not
  count.
- **Outside**: a room-wall vertex whose (x, y) lies outside the bounding box of
  the exterior walls' vertices by more than ``tol``: a room drawn beyond the
  house it belongs to. (The box is a lower bound on the faults: a room in the
  notch of an L-shaped house is inside the box.)
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

from housewire_data.format.house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, SEMANTIC_ROOM, House

from .connectivity import merged_lines

__all__ = ["PARTS", "WALLS", "part_dangling", "off_axis", "rooms_outside", "fault_summary"]

PARTS = {"exterior": SEMANTIC_EXTERIOR, "rooms": SEMANTIC_ROOM, "roof": SEMANTIC_ROOF}
#: The parts whose segments are walls: each runs along one axis in a real house.
WALLS = {"exterior": SEMANTIC_EXTERIOR, "rooms": SEMANTIC_ROOM}


def part_dangling(vertices: np.ndarray, lines: np.ndarray, semantic: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dangling vertices per part.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    semantic : (L,) int
        Per segment its part (``SEMANTIC_*``).

    Returns
    -------
    dangling, used : (len(PARTS),) int64 each
        Per part of :data:`PARTS`, the vertices its segments use that have
        one segment in all (any part's), and the vertices its segments use.
    """
    l = merged_lines(vertices, lines)
    keep = l[:, 0] != l[:, 1]  # a zero-length segment joins nothing
    l, sem = l[keep], np.asarray(semantic)[keep]
    degree = np.bincount(l.ravel(), minlength=len(vertices))
    dangling, used = np.zeros(len(PARTS), np.int64), np.zeros(len(PARTS), np.int64)
    for k, s in enumerate(PARTS.values()):
        v = np.unique(l[sem == s])
        used[k], dangling[k] = len(v), int(np.sum(degree[v] == 1))
    return dangling, used


def off_axis(vertices: np.ndarray, lines: np.ndarray, semantic: np.ndarray,
             eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Wall segments along which more than one coordinate changes, per wall part.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    semantic : (L,) int
    eps : float
        A coordinate changes where its endpoints differ by more than this.

    Returns
    -------
    off, walls : (len(WALLS),) int64 each
        Per part of :data:`WALLS`, its segments that change two or three
        coordinates, and its segments of non-zero length.
    """
    v = np.asarray(vertices, np.float64)
    lines, semantic = np.asarray(lines, np.int64), np.asarray(semantic)
    changed = (np.abs(v[lines[:, 0]] - v[lines[:, 1]]) > eps).sum(1)  # (L,) coordinates that change
    off, walls = np.zeros(len(WALLS), np.int64), np.zeros(len(WALLS), np.int64)
    for k, s in enumerate(WALLS.values()):
        c = changed[semantic == s]
        off[k], walls[k] = int(np.sum(c > 1)), int(np.sum(c > 0))
    return off, walls


def rooms_outside(vertices: np.ndarray, lines: np.ndarray, semantic: np.ndarray,
                  tol: float = 1e-3) -> tuple[int, int]:
    """Room-wall vertices outside the exterior walls' bounding box (x, y) by more than ``tol``.

    Returns
    -------
    outside, rooms : int
        Those vertices, and all room-wall vertices (distinct coordinates). A
        house without exterior walls has every room vertex outside.
    """
    v = np.asarray(vertices, np.float64)
    lines, semantic = np.asarray(lines, np.int64), np.asarray(semantic)
    in_room = semantic == SEMANTIC_ROOM
    _, first = np.unique(merged_lines(v, lines)[in_room].ravel(), return_index=True)  # one vertex per coordinate
    room = v[lines[in_room].ravel()[first]]
    ext = v[np.unique(lines[semantic == SEMANTIC_EXTERIOR])]
    if not len(ext):
        return len(room), len(room)
    lo, hi = ext[:, :2].min(0) - tol, ext[:, :2].max(0) + tol
    out = ((room[:, :2] < lo) | (room[:, :2] > hi)).any(1)
    return int(out.sum()), len(room)


def fault_summary(houses: Iterable[House], tol: float = 1e-3) -> dict:
    """The diagnostics of a set of houses, pooled over its vertices.

    Returns
    -------
    dict
        ``houses``; ``dangling_pct`` (per part of :data:`PARTS`, percent of
        that part's vertices); ``off_axis_pct`` (per part of :data:`WALLS`,
        percent of its segments); ``roof_segments`` (mean per house);
        ``rooms_outside_pct`` (percent of room-wall vertices);
        ``houses_with_rooms_outside_pct``.
    """
    dangling, used = np.zeros(len(PARTS), np.int64), np.zeros(len(PARTS), np.int64)
    off, walls = np.zeros(len(WALLS), np.int64), np.zeros(len(WALLS), np.int64)
    outside = rooms = with_outside = n = 0
    roof = []
    for h in houses:
        d, u = part_dangling(h.vertices, h.lines, h.semantic)
        dangling, used = dangling + d, used + u
        o, w = off_axis(h.vertices, h.lines, h.semantic)
        off, walls = off + o, walls + w
        o, r = rooms_outside(h.vertices, h.lines, h.semantic, tol)
        outside, rooms, with_outside = outside + o, rooms + r, with_outside + (o > 0)
        roof.append(int(np.sum(np.asarray(h.semantic) == SEMANTIC_ROOF)))
        n += 1
    pct = lambda a, b: 100.0 * a / b if b else 0.0  # noqa: E731
    return {
        "houses": n,
        "dangling_pct": {name: pct(int(dangling[k]), int(used[k])) for k, name in enumerate(PARTS)},
        "off_axis_pct": {name: pct(int(off[k]), int(walls[k])) for k, name in enumerate(WALLS)},
        "roof_segments": float(np.mean(roof)) if roof else 0.0,
        "rooms_outside_pct": pct(outside, rooms),
        "houses_with_rooms_outside_pct": pct(with_outside, n),
    }
