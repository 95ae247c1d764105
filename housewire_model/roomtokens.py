"""Room-type tokens: a marker segment at the start of each room component.

With ``transformer.room_tokens`` a house's sequence carries, before the
first segment of every room component, one *marker segment* whose four
tokens are all ``marker_base + t``: ``t`` the room's RPLAN type
(0 .. 12), or 13 for a room of unknown type. The exterior (first) and the
roof (last) get no marker. A sampled sequence is split back into its code
segments and, per segment, the type of the marker before it
(:func:`split_markers`), which :func:`~housewire_model.decode.segments_to_house`
gives to the room component that starts there (one marker, one room: a
second component starting after the same marker, a fragment, stays of
unknown type): decoded samples carry ``room_type``, so a room program can
be checked.

Markers sit in the vocabulary after the end token: codes ``0 .. K - 1``,
the end token ``K``, markers ``K + 1 .. K + 14``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from housewire_data.format.house import SEMANTIC_ROOM, House

if TYPE_CHECKING:
    import torch

__all__ = ["N_ROOM_TYPES", "N_MARKERS", "UNKNOWN_ROOM", "room_starts", "insert_markers", "split_markers",
           "marker_count"]

#: RPLAN's room categories 0 .. 12 (living room .. wall-in; docs/rplan-format.md).
N_ROOM_TYPES = 13
#: The marker of a room whose type is unknown (-1) or outside RPLAN's room categories.
UNKNOWN_ROOM = N_ROOM_TYPES
#: Marker tokens: one per room type and one for unknown.
N_MARKERS = N_ROOM_TYPES + 1


def room_starts(house: House) -> np.ndarray:
    """The marker each segment is preceded by.

    Returns
    -------
    (L,) int64
        At the first segment (in stored order) of each room component, its
        marker index (the room type, or :data:`UNKNOWN_ROOM`); -1 elsewhere.
    """
    L = len(house.lines)
    out = np.full(L, -1, np.int64)
    if L == 0:
        return out
    comp = np.asarray(house.component, np.int64)
    _, first = np.unique(comp, return_index=True)
    for i in first:
        if int(house.semantic[i]) != SEMANTIC_ROOM:
            continue
        t = int(house.room_type[comp[i]])
        out[i] = t if 0 <= t < N_ROOM_TYPES else UNKNOWN_ROOM
    return out


def marker_count(house: House) -> int:
    """How many marker segments the house's sequence carries (its room components)."""
    return int(np.count_nonzero(room_starts(house) >= 0))


def insert_markers(tokens: "torch.Tensor", mask: "torch.Tensor", starts: "torch.Tensor",
                   marker_base: int) -> tuple["torch.Tensor", "torch.Tensor"]:
    """Put a marker segment before every segment that starts a room.

    Parameters
    ----------
    tokens : (B, S, 4) int64
    mask : (B, S) bool
        Real segments, each row's first.
    starts : (B, S) int64
        Per segment its marker index (:func:`room_starts`), -1 for none (padding: -1).
    marker_base : int
        The token of marker 0 (the codebook size + 1).

    Returns
    -------
    tokens : (B, S2, 4) int64
    mask : (B, S2) bool
        ``S2`` the longest row's segments plus markers; padding 0 / False.
    """
    import torch

    B, S, T = tokens.shape
    has = (starts >= 0) & mask
    shift = torch.cumsum(has.long(), dim=1)  # markers up to and including this segment
    pos = torch.arange(S, device=tokens.device) + shift  # the segment's new position
    n = mask.sum(1) + has.sum(1)
    S2 = int(n.max()) if B else 0
    out = tokens.new_zeros(B, S2 + 1, T)  # one spare row takes the padding's writes
    pos = torch.where(mask, pos, torch.full_like(pos, S2))
    out.scatter_(1, pos[..., None].expand(B, S, T), tokens)
    mpos = torch.where(has, pos - 1, torch.full_like(pos, S2))
    marker = (starts.clamp(min=0) + marker_base)[..., None].expand(B, S, T)
    out.scatter_(1, mpos[..., None].expand(B, S, T), marker)
    new_mask = torch.arange(S2, device=tokens.device)[None] < n[:, None]
    return out[:, :S2].masked_fill(~new_mask[..., None], 0), new_mask


def split_markers(seq: np.ndarray, marker_base: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A sampled sequence to its code segments and each one's room type.

    Parameters
    ----------
    seq : (S, 4) int
        Segments, markers among them (a row whose first token is ``>= marker_base``).
    marker_base : int

    Returns
    -------
    codes : (S', 4) int64
        The code segments, in order.
    room_type : (S',) int16
        The room type of the marker last seen before each segment (-1 where
        that marker is "unknown"), -2 before the first marker.
    section : (S',) int64
        Which marker that is (0, 1, ... in sequence order; -1 before the first).
    """
    seq = np.asarray(seq, np.int64).reshape(-1, 4)
    is_marker = seq[:, 0] >= marker_base
    t = seq[:, 0] - marker_base
    t = np.where(t >= N_ROOM_TYPES, -1, t)
    current = np.where(is_marker, t, -2)
    # the last marker at or before each row: a running "latest index"
    idx = np.where(is_marker, np.arange(len(seq)), -1)
    latest = np.maximum.accumulate(idx) if len(seq) else idx
    types = np.where(latest >= 0, current[np.maximum(latest, 0)], -2)
    ordinal = np.cumsum(is_marker) - 1  # the marker's number, at and after it
    section = np.where(latest >= 0, ordinal, -1)
    return seq[~is_marker], types[~is_marker].astype(np.int16), section[~is_marker].astype(np.int64)
