"""The orders of vertices and segments a house is stored in.

``semantic`` (what the paper's model is trained on, reproduced from the
published files): components exterior first, rooms by their smallest (y, x)
vertex, roof last; vertices in three blocks (exterior, all rooms, roof), each
sorted by (z, y, x); each component's segments breadth-first from its first
vertex, neighbours taken in vertex order, lower index first.

``zyx`` (the paper's ablation): every vertex sorted by (z, y, x), segments
sorted by their (lower, higher) vertex indices; components keep their semantic
numbering but their segments are no longer contiguous.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, House

__all__ = ["ORDERS", "component_order", "bfs_segments", "semantic_order", "zyx_order", "apply_order"]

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


def _adjacency(lines: np.ndarray) -> dict[int, list[int]]:
    adj: dict[int, list[int]] = {}
    for a, b in lines.tolist():
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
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
    segment written lower index first.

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
    """The house in the published semantic order (see the module docstring)."""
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
    # components are disjoint: one adjacency serves every component's walk
    adj = _adjacency(lines)
    # each component's first vertex (room vertices interleave: one block sorted together)
    starts = np.full(len(order), len(vcomp), dtype=np.int64)
    np.minimum.at(starts, vcomp, np.arange(len(vcomp)))
    out_lines, out_comp = [], []
    for c, start in enumerate(starts.tolist()):
        bfs = _bfs(adj, start)
        out_lines += bfs
        out_comp.append(np.full(len(bfs), c, dtype=np.int32))
    comp = np.concatenate(out_comp)
    return House.make(house.vertices[new_order], np.array(out_lines, dtype=np.int64), sem_of[comp], comp, room_type,
                      house.source, **house.labels())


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
