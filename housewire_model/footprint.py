"""The exterior's box in the sequence (``transformer.footprint_input``; docs/model.md, "The exterior's box
in the sequence").

Given the real exterior, the shipped transformer puts rooms outside it as often as it does alone: it reads
code indices, and where an exterior ends is spread over its codes. With this option, every code segment
after the exterior also reads the exterior's bounding box (its decoded bins: lowest and highest x, y and z),
as Fourier features projected to the model's width (zero-initialized: a model with the option starts as the
one without it) and added to the segment's token embeddings, as the geometry input's coordinates are.

- **The exterior** is the sequence's first component by vertex code pairs: its first code segment and each
  next one that shares a code pair with one before it; the first code segment that shares none begins the
  rest of the house (in the semantic order a component is contiguous and each of its segments touches an
  earlier one). That segment and every one after it read the box; the exterior's own read none (-1).
- **The box** is the exterior's code segments decoded alone (``ae.decode_all`` on them, no segment after
  them): what the sampler can decode when the first segment after the exterior is drawn. Training decodes
  the same tokens the same way, so for the same sequence training and sampling read the same box exactly
  (tested).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch

from .geometry import NONE, _markers_inserted, _pairs

__all__ = ["exterior_length", "decoded_box", "footprint_coords", "DecodedFootprint"]


def exterior_length(codes: np.ndarray) -> int | None:
    """Code segments of the exterior: the index of the first code segment that shares no vertex code pair
    with the segments before it (None: the sequence is one component so far).

    Parameters
    ----------
    codes : (S, 4) int
        Code segments (no markers).

    Examples
    --------
    >>> exterior_length(np.array([[1, 1, 2, 2], [2, 2, 3, 3], [7, 7, 8, 8], [3, 3, 1, 1]]))
    2
    >>> exterior_length(np.array([[1, 1, 2, 2], [2, 2, 3, 3]])) is None
    True
    """
    codes = np.asarray(codes, np.int64).reshape(-1, 4)
    seen: set[tuple[int, int]] = set()
    for c, seg in enumerate(codes):
        pairs = set(_pairs(seg))
        if c and not pairs & seen:
            return c
        seen |= pairs
    return None


def decoded_box(decode: Callable, codes: np.ndarray | torch.Tensor) -> torch.Tensor:
    """The exterior's box: its code segments (E, 4) decoded alone, lowest and highest bin per axis.

    Returns
    -------
    (6,) int64
        ``(lo_x, lo_y, lo_z, hi_x, hi_y, hi_z)``.
    """
    tokens = torch.as_tensor(codes, dtype=torch.long)[None]
    xyz = decode(tokens)[0].reshape(-1, 3).cpu()
    return torch.cat([xyz.min(0).values, xyz.max(0).values]).long()


def footprint_coords(tokens: torch.Tensor, mask: torch.Tensor, decode: Callable,
                     starts: torch.Tensor | None = None) -> torch.Tensor:
    """Training-time box rows of a token batch.

    Parameters
    ----------
    tokens : (B, L, 4) int64
        Code segments (before any marker is inserted).
    mask : (B, L) bool
    decode : callable
        ``decode(tokens (1, E, 4)) -> (1, E, 6)`` bins (the autoencoder's ``decode_all``).
    starts : (B, L) int64, optional
        The marker before each segment (``SegmentBatch.room_start``), for a model with room-type tokens:
        marker rows (-1) are inserted as :func:`~housewire_model.roomtokens.insert_markers` does.

    Returns
    -------
    (B, S, 6) int64
        The exterior's decoded box on each code segment after the exterior, -1 elsewhere.
    """
    B, L, _ = tokens.shape
    out = torch.full((B, L, 6), NONE, dtype=torch.long, device=tokens.device)
    for b in range(B):
        n = int(mask[b].sum())
        seq = tokens[b, :n]
        e = exterior_length(seq.cpu().numpy())
        if e is not None:
            out[b, e:n] = decoded_box(decode, seq[:e]).to(tokens.device)
    return out if starts is None else _markers_inserted(out, mask, starts)


class DecodedFootprint:
    """Sampling-time box rows: what :func:`footprint_coords` gives in training, as segments complete.

    Parameters
    ----------
    decode : callable
        As for :func:`footprint_coords`.
    marker_base : int, optional
        Tokens from this one on are room-type markers (their segments read -1 and are not code segments).
    """

    def __init__(self, decode: Callable, marker_base: int | None = None):
        self.decode, self.marker_base = decode, marker_base
        self.start(0)

    def start(self, batch: int) -> None:
        """Forget every sequence; ``batch`` new empty ones."""
        self.codes: list[list[np.ndarray]] = [[] for _ in range(batch)]
        self.seen: list[set] = [set() for _ in range(batch)]
        self.box: list[torch.Tensor | None] = [None] * batch

    def read(self, segment: torch.Tensor, live: torch.Tensor | None = None) -> torch.Tensor:
        """The box row of one complete segment per sequence: (B, 4) int64 tokens -> (B, 6) int64."""
        seg = segment.detach().cpu().numpy().astype(np.int64)
        alive = np.ones(len(seg), bool) if live is None else live.detach().cpu().numpy().astype(bool)
        out = torch.full((len(seg), 6), NONE, dtype=torch.long)
        for b in range(len(seg)):
            if not alive[b] or (self.marker_base is not None and seg[b, 0] >= self.marker_base):
                continue
            pairs = set(_pairs(seg[b]))
            if self.box[b] is None and self.codes[b] and not pairs & self.seen[b]:
                self.box[b] = decoded_box(self.decode, np.stack(self.codes[b]))
            self.codes[b].append(seg[b])
            self.seen[b] |= pairs
            if self.box[b] is not None:
                out[b] = self.box[b]
        return out.to(segment.device)
