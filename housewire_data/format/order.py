"""The orders of vertices and segments a house is stored in.

``semantic`` (what the paper's model is trained on, reproduced from the
published files): components exterior first, rooms by their smallest (y, x)
vertex, roof last; vertices in three blocks (exterior, all rooms, roof), each
sorted by (z, y, x); each segment written with its endpoints in (x, y, z)
order (:func:`orient_xyz`); each component's segments breadth-first from its
first vertex, a vertex's segments taken in the order of the oriented
``(first, second)`` index pairs sorted.

Both rules are the published ones, derived from the six published houses in
``shared/reference``:

* every one of their 1,090 segments has its endpoint of smaller x first (on
  equal x, smaller y; then smaller z). On walls (axis-aligned, vertices
  sorted by (z, y, x)) that is lower index first; on the roof it writes a hip
  from its ridge end down to its eave corner wherever the ridge end has the
  smaller x, which is why 2 to 13 roof segments of each published house have
  first index > second;
* their segment arrays are what the authors' pipeline plausibly did: the
  oriented segments sorted by index pair, put in a graph in that order, and
  walked edge by edge breadth-first (``networkx.edge_bfs``) from each
  component's first vertex. That reproduces all six whole arrays exactly;
  taking a vertex's neighbours in plain index order instead reproduces the
  walls (where the two orders agree) and only 4 of the 6 roofs.

``zyx`` (the paper's ablation): every vertex sorted by (z, y, x), segments
sorted by their (lower, higher) vertex indices; components keep their semantic
numbering but their segments are no longer contiguous.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, House

__all__ = ["ORDERS", "apply_order", "bfs_segments", "component_order", "orient_xyz", "semantic_order", "zyx_order"]

ORDERS = ("semantic", "zyx")


def _zyx(vertices: np.ndarray, idx: np.ndarray) -> np.ndarray:
    v = vertices[idx]
    return idx[np.lexsort((v[:, 0], v[:, 1], v[:, 2]))]


def component_order(vertices: np.ndarray, lines: np.ndarray, semantic: np.ndarray, component: np.ndarray) -> list[int]:
    """Old component ids in semantic order: exterior, rooms by smallest (y, x) vertex, roof.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    semantic, component : (L,)
    """
    comps, first_seg = np.unique(component, return_index=True)
    sem = semantic[first_seg]
    rank = np.where(sem == SEMANTIC_EXTERIOR, 0, np.where(sem == SEMANTIC_ROOF, 2, 1))
    # every (component, vertex) incidence, sorted by component then (y, x): the first of each run
    c = np.concatenate([component, component])
    v = np.concatenate([lines[:, 0], lines[:, 1]])
    o = np.lexsort((vertices[v, 0], vertices[v, 1], c))
    firsts = o[np.r_[True, c[o][1:] != c[o][:-1]]]
    ymin, xmin = vertices[v[firsts], 1], vertices[v[firsts], 0]
    return comps[np.lexsort((comps, xmin, ymin, rank))].tolist()


def _adjacency(lines: np.ndarray, sort: bool = True) -> dict[int, list[int]]:
    """Each vertex's neighbours: in index order, or (``sort=False``) in the order of ``lines``."""
    adj: dict[int, list[int]] = {}
    for a, b in lines.tolist():
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    if sort:
        for v in adj.values():
            v.sort()
    return adj


def _bfs(adj: dict[int, list[int]], start: int) -> list[tuple[int, int]]:
    out, listed, seen = [], set(), {start}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        for w in adj.get(u, ()):
            e = (u, w) if u < w else (w, u)
            if e not in listed:
                listed.add(e)
                out.append(e)
            if w not in seen:
                seen.add(w)
                queue.append(w)
    return out


def bfs_segments(lines: np.ndarray, start: int) -> np.ndarray:
    """A connected component's segments breadth-first from ``start``.

    All segments of the start vertex first (neighbours in index order), then
    the unlisted segments of the vertices reached from it, and so on; each
    segment written lower index first. (:func:`semantic_order` walks the same
    way but takes a vertex's segments in the published order, see the module
    docstring.)

    Parameters
    ----------
    lines : (L, 2) int
        The component's segments (new vertex indices).
    start : int

    Returns
    -------
    (L, 2) int64
    """
    return np.array(_bfs(_adjacency(lines), start), dtype=np.int64).reshape(-1, 2)


def orient_xyz(vertices: np.ndarray, lines: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Each segment with its endpoints in (x, y, z) order, as the published files write them.

    The first endpoint has the smaller x; where the two x differ by at most
    ``tol`` (a ridge along y, whose computed ends can differ in the last bit),
    the smaller y; then the smaller z.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    tol : float
        Coordinates closer than this count as equal.

    Returns
    -------
    (L, 2) int64
        ``lines`` with some rows swapped; the segment order is kept.
    """
    lines = np.asarray(lines, dtype=np.int64).reshape(-1, 2)
    d = vertices[lines[:, 1]] - vertices[lines[:, 0]]
    swap = np.zeros(len(lines), dtype=bool)
    undecided = np.ones(len(lines), dtype=bool)
    for k in range(3):
        decided = undecided & (np.abs(d[:, k]) > tol)
        swap |= decided & (d[:, k] < 0)
        undecided &= ~decided
    out = lines.copy()
    out[swap] = lines[swap, ::-1]
    return out


def _relabel(house: House, order: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    new_id = np.empty(int(house.component.max()) + 1, dtype=np.int32)
    new_id[order] = np.arange(len(order), dtype=np.int32)
    comp = new_id[house.component]
    # room_type follows its component; it is indexed by the old id
    room_type = house.room_type[order]
    sem_of = np.zeros(len(order), dtype=np.uint8)
    sem_of[comp] = house.semantic
    return comp, room_type, sem_of


def semantic_order(house: House) -> House:
    """The house in the published semantic order and segment orientation (see the module docstring)."""
    order = component_order(house.vertices, house.lines, house.semantic, house.component)
    comp, room_type, sem_of = _relabel(house, order)
    # vertex blocks: exterior, all rooms together, roof; each sorted by (z, y, x)
    vertex_comp = np.full(len(house.vertices), -1, dtype=np.int64)
    vertex_comp[house.lines[:, 0]] = comp
    vertex_comp[house.lines[:, 1]] = comp
    used = np.flatnonzero(vertex_comp >= 0)
    block = np.where(sem_of[vertex_comp[used]] == SEMANTIC_EXTERIOR, 0, np.where(sem_of[vertex_comp[used]] == SEMANTIC_ROOF, 2, 1))
    new_order = np.concatenate([_zyx(house.vertices, used[block == k]) for k in range(3)])
    remap = np.full(len(house.vertices), -1, dtype=np.int64)
    remap[new_order] = np.arange(len(new_order))
    lines = remap[house.lines]
    vcomp = vertex_comp[new_order]
    vertices = house.vertices[new_order]
    # the published walk: a vertex's segments in the order of the oriented index pairs sorted
    # (components are disjoint: one adjacency serves every component's walk)
    oriented = orient_xyz(vertices, lines)
    adj = _adjacency(oriented[np.lexsort((oriented[:, 1], oriented[:, 0]))], sort=False)
    # each component's first vertex (room vertices interleave: one block sorted together)
    starts = np.full(len(order), len(vcomp), dtype=np.int64)
    np.minimum.at(starts, vcomp, np.arange(len(vcomp)))
    out_lines, out_comp = [], []
    for c, start in enumerate(starts.tolist()):
        bfs = _bfs(adj, start)
        out_lines += bfs
        out_comp.append(np.full(len(bfs), c, dtype=np.int32))
    comp = np.concatenate(out_comp)
    lines = orient_xyz(vertices, np.array(out_lines, dtype=np.int64))
    return House.make(vertices, lines, sem_of[comp], comp, room_type, house.source, **house.labels())


def zyx_order(house: House) -> House:
    """Every vertex by (z, y, x), segments by (lower, higher) index; components renumbered semantically."""
    order = component_order(house.vertices, house.lines, house.semantic, house.component)
    comp, room_type, sem_of = _relabel(house, order)
    used = np.unique(house.lines)
    new_order = _zyx(house.vertices, used)
    remap = np.full(len(house.vertices), -1, dtype=np.int64)
    remap[new_order] = np.arange(len(new_order))
    lines = np.sort(remap[house.lines], axis=1)
    k = np.lexsort((lines[:, 1], lines[:, 0]))
    return House.make(house.vertices[new_order], lines[k], sem_of[comp[k]], comp[k], room_type, house.source,
                      **house.labels())


def apply_order(house: House, order: str) -> House:
    if order == "semantic":
        return semantic_order(house)
    if order == "zyx":
        return zyx_order(house)
    raise ValueError(f"unknown order {order!r} (known: {', '.join(ORDERS)})")
