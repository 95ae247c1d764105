"""Decoded segments to houses (numpy, no torch).

The decoder writes two endpoints per segment; endpoints with identical
coordinates (the same bins) are merged into one vertex, zero-length and
repeated segments are dropped, and connected components are labelled in the
order the sequence implies: the first component to appear is the exterior,
the last the roof, the others rooms (type unknown, -1, unless the sequence
carried room-type tokens: then a room takes the type of the marker before its
first segment). The house is then put
in the dataset's segment order and checked like any stored house.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from housewire_data.format.components import vertex_components
from housewire_data.format.house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, SEMANTIC_ROOM, House
from housewire_data.format.order import apply_order
from housewire_data.format.validate import check_geometry, check_semantics

__all__ = ["Decoded", "segments_to_house"]


@dataclass
class Decoded:
    house: House | None  # None when the segments make no valid house
    problem: str | None  # why not
    zero_length: int = 0  # segments dropped because both endpoints merged
    repeated: int = 0  # segments dropped as repeats of an earlier one


def segments_to_house(coords: np.ndarray, order: str = "semantic", room_types: np.ndarray | None = None,
                      sections: np.ndarray | None = None) -> Decoded:
    """A house from segment endpoint coordinates.

    Parameters
    ----------
    coords : (S, 6) float
        ``(x0, y0, z0, x1, y1, z1)`` per segment, in sequence order.
    order : str
        The segment order to store the house in ("semantic" or "zyx").
    room_types : (S,) int, optional
        Per segment, the room type of the marker before it
        (:func:`~housewire_model.roomtokens.split_markers`; -1 unknown, -2
        none): a room component takes the value at its first segment.
    sections : (S,) int, optional
        Per segment, which marker it follows: only the first room component
        to start after a marker takes its type (the others are fragments,
        of unknown type).

    Examples
    --------
    >>> square = np.array([[0, 0, 0, 1, 0, 0], [1, 0, 0, 1, 1, 0], [1, 1, 0, 0, 1, 0], [0, 1, 0, 0, 0, 0]]) * 0.5
    >>> d = segments_to_house(square)
    >>> len(d.house.vertices), len(d.house.lines), d.problem
    (4, 4, None)
    """
    coords = np.asarray(coords, np.float64).reshape(-1, 6)
    if len(coords) == 0:
        return Decoded(None, "no segments")
    verts, inverse = np.unique(coords.reshape(-1, 3), axis=0, return_inverse=True)
    lines = inverse.reshape(-1, 2)
    nonzero = lines[:, 0] != lines[:, 1]
    zero = int((~nonzero).sum())
    lines = lines[nonzero]
    _, first = np.unique(np.sort(lines, axis=1), axis=0, return_index=True)
    keep = np.sort(first)
    repeated = len(lines) - len(keep)
    lines = lines[keep]
    source = np.flatnonzero(nonzero)[keep]  # each kept segment's index in the sequence
    if len(lines) == 0:
        return Decoded(None, "every segment has zero length", zero, repeated)
    used, lines = np.unique(lines, return_inverse=True)
    lines = lines.reshape(-1, 2)
    verts = verts[used]
    raw = vertex_components(len(verts), lines)[lines[:, 0]]
    # components numbered by first appearance in the sequence
    _, first_seg = np.unique(raw, return_index=True)
    rank = np.empty(len(first_seg), np.int64)
    rank[np.argsort(first_seg)] = np.arange(len(first_seg))
    comp = rank[raw]
    C = len(first_seg)
    sem_of = np.full(C, SEMANTIC_ROOM, np.uint8)
    sem_of[0] = SEMANTIC_EXTERIOR
    if C > 1:
        sem_of[-1] = SEMANTIC_ROOF
    types = np.full(C, -1, np.int16)
    if room_types is not None and C > 2:
        at = source[first_seg[np.argsort(rank)]]  # each component's first segment in the sequence
        t = np.maximum(np.asarray(room_types, np.int64)[at], -1)
        if sections is not None:
            sec = np.asarray(sections, np.int64)[at]
            _, once = np.unique(sec[1:-1], return_index=True)
            keep = np.zeros(C - 2, bool)
            keep[once] = True
            t[1:-1] = np.where(keep & (sec[1:-1] >= 0), t[1:-1], -1)
        types[1:-1] = t[1:-1]
    house = House.make(verts, lines, sem_of[comp], comp, types)
    house = apply_order(house, order)
    problems = check_geometry(house.vertices, house.lines.astype(np.int64))
    if not problems:
        problems = check_semantics(len(house.vertices), house.lines, house.semantic, house.component,
                                   house.room_type, contiguous=order == "semantic")
    if problems:
        return Decoded(None, "; ".join(problems), zero, repeated)
    return Decoded(house, None, zero, repeated)
