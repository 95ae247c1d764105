"""Geometry in the sequence: the vertex coordinates the transformer reads
(``transformer.geometry_input``; docs/model.md, "Geometry in the sequence").

The transformer reads code indices; with this option each token of a
complete segment also reads where its vertex is: the vertex's quantized
coordinates as Fourier features (sin and cos of ``2^k pi x`` per axis, ``x``
the bin centre in [-1, 1]), projected to the model's width and added to the
token embeddings that the coarse stage and the fine stage's context read.
The projection starts at zero, so a model with the option starts exactly as
the one without it (``--init`` from an older checkpoint continues it).

The autoencoder's decoder reads a segment's neighbours on both sides, so a
position is known only some segments after its own (``transformer.geometry_lag``,
8: decoded from the segments before it alone, a vertex is 8 bins off on
average, with 8 after it one). So each code segment ``c`` reads two sets of
coordinates, summed after their own projections: *now*, its endpoints'
where the vertex first appeared ``lag`` or more segments before (a vertex
it repeats), and *delayed*, the endpoints of segment ``c - lag``.

* In training they are the house's own quantized coordinates
  (:func:`sequence_coords`);
* when sampling, the decoded ones (:class:`DecodedGeometry`).

For the same sequence, training and sampling read the same coordinates
wherever the autoencoder decodes its houses exactly (tested: the reader,
given each house's own bins as its decoder, reads what training reads).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

__all__ = ["fourier_features", "sequence_coords", "segment_bins", "DecodedGeometry", "GeometryEmbedding"]

#: A row without coordinates (a room-type marker, padding).
NONE = -1


def fourier_features(coords: torch.Tensor, n_bins: int, frequencies: int) -> torch.Tensor:
    """Fourier features of quantized coordinates.

    Parameters
    ----------
    coords : (..., 3) int64
        Bins ``0 .. n_bins - 1`` per axis; -1 for a vertex without coordinates.
    n_bins : int
    frequencies : int

    Returns
    -------
    (..., 6 * frequencies) float32
        ``sin(2^k pi x), cos(2^k pi x)`` for each axis and ``k < frequencies``,
        ``x`` the bin centre; all zero where a vertex has no coordinates.
    """
    x = -1.0 + (coords.float() + 0.5) * (2.0 / n_bins)  # features.dequantize, in torch
    freq = torch.pi * 2.0 ** torch.arange(frequencies, device=coords.device, dtype=torch.float32)
    ang = x[..., None] * freq  # (..., 3, F)
    f = torch.cat([torch.sin(ang), torch.cos(ang)], dim=-1).flatten(-2)  # (..., 6F)
    known = (coords >= 0).all(-1, keepdim=True)
    return f * known.to(f.dtype)


class GeometryEmbedding(nn.Module):
    """Segment endpoint bins (..., 6) to one embedding per token (..., 4, dim):
    ``[v0, v0, v1, v1]`` (a token reads its own vertex). The projection has
    no bias and starts at zero, so unknown coordinates add nothing and a
    fresh embedding changes no output.

    Parameters
    ----------
    dim : int
    n_bins : int
    frequencies : int
    """

    def __init__(self, dim: int, n_bins: int, frequencies: int):
        super().__init__()
        self.n_bins, self.frequencies = int(n_bins), int(frequencies)
        self.project = nn.Linear(6 * self.frequencies, dim, bias=False)
        nn.init.zeros_(self.project.weight)

    def forward(self, coords: torch.Tensor) -> torch.Tensor:
        """(..., 6) int64 endpoint bins -> (..., 4, dim)."""
        v = coords.reshape(*coords.shape[:-1], 2, 3)
        e = self.project(fourier_features(v, self.n_bins, self.frequencies))  # (..., 2, dim)
        return e.repeat_interleave(2, dim=-2)


def sequence_coords(tokens: torch.Tensor, bins: torch.Tensor, mask: torch.Tensor, lag: int,
                    starts: torch.Tensor | None = None) -> torch.Tensor:
    """Training-time coordinates of a token batch: each house's own.

    Per code segment ``c`` the transformer reads two coordinate sets:

    * *now*: per endpoint, the coordinates of its vertex where that vertex's
      code pair first appeared at segment ``c - lag`` or before (so its
      position is known when sampling: see :class:`DecodedGeometry`), else -1;
    * *delayed*: the endpoints of segment ``c - lag`` (-1 for ``c < lag``).

    Parameters
    ----------
    tokens : (B, L, 4) int64
        The code segments (before any room-type marker is inserted).
    bins : (B, L, 6) int64
        The houses' quantized endpoints (:class:`~housewire_model.data.SegmentBatch` ``bins``).
    mask : (B, L) bool
        Real segments.
    lag : int
        ``transformer.geometry_lag``.
    starts : (B, L) int64, optional
        For a model with room-type tokens: the marker before each segment
        (``SegmentBatch.room_start``); the coordinates then get a row of -1
        where :func:`~housewire_model.roomtokens.insert_markers` puts a marker.

    Returns
    -------
    (B, S, 12) int64
        *now* (6) then *delayed* (6) per row of the token batch (markers
        inserted); -1 for markers, padding and what is not known yet.
    """
    B, L, _ = bins.shape
    pid = tokens.reshape(B, 2 * L, 2)
    pid = pid[..., 0] * (int(tokens.max()) + 1 if tokens.numel() else 1) + pid[..., 1]  # one id per code pair
    valid = mask.repeat_interleave(2, dim=1)  # (B, 2L) real endpoints
    same = (pid[:, :, None] == pid[:, None, :]) & valid[:, None, :]
    first = same.to(torch.uint8).argmax(-1)  # each endpoint's first endpoint of the same code pair
    src = bins.reshape(B, 2 * L, 3).gather(1, first[..., None].expand(-1, -1, 3))
    seg = torch.arange(2 * L, device=bins.device) // 2
    known = (first // 2 <= seg - lag) & valid
    now = src.masked_fill(~known[..., None], NONE).reshape(B, L, 6)
    own = segment_bins(bins, mask)
    delayed = torch.cat([own.new_full((B, min(lag, L), 6), NONE), own[:, : max(L - lag, 0)]], dim=1)
    out = torch.cat([now, delayed.masked_fill(~mask[..., None], NONE)], dim=-1)
    return out if starts is None else _markers_inserted(out, mask, starts)


def _markers_inserted(rows: torch.Tensor, mask: torch.Tensor, starts: torch.Tensor) -> torch.Tensor:
    """Per-segment rows (B, L, K) with a row of -1 where
    :func:`~housewire_model.roomtokens.insert_markers` puts a marker, and -1
    for padding: (B, S, K)."""
    from .roomtokens import insert_markers

    out, new_mask = insert_markers(rows, mask, starts, 0)
    flag, _ = insert_markers(rows.new_zeros(*rows.shape[:2], 1), mask, starts, 1)  # marker rows: >= 1
    return out.masked_fill((flag > 0) | ~new_mask[..., None], NONE)


def segment_bins(bins: torch.Tensor, mask: torch.Tensor, starts: torch.Tensor | None = None) -> torch.Tensor:
    """Each row's own endpoint bins, aligned with the token batch: the
    targets of ``transformer.vertex_head``.

    Parameters
    ----------
    bins : (B, L, 6) int64
        The houses' quantized endpoints (``SegmentBatch.bins``).
    mask : (B, L) bool
        Real segments.
    starts : (B, L) int64, optional
        For a model with room-type tokens, the marker before each segment
        (``SegmentBatch.room_start``): marker rows are inserted as in
        :func:`~housewire_model.roomtokens.insert_markers`.

    Returns
    -------
    (B, S, 6) int64
        -1 for markers and padding.
    """
    out = bins.masked_fill(~mask[..., None], NONE)
    return out if starts is None else _markers_inserted(out, mask, starts)


class DecodedGeometry:
    """Sampling-time coordinates: what :func:`sequence_coords` gives in
    training, from decoded positions.

    Parameters
    ----------
    ae : SegmentAutoencoder or None
        Decodes code segments to bins (``decode`` instead, if given).
    lag : int
        ``transformer.geometry_lag``: when code segment ``c`` is complete,
        segment ``c - lag`` is decoded from the code segments ``0 .. c``
        (the decoder reads both sides of a segment: decoded without the
        segments after it, a position is wrong by 8 bins on average; with
        8 after it, by one).
    marker_base : int, optional
        The sequences carry room-type markers from this token on: a marker
        segment reads no coordinates and is not decoded.
    device : str or torch.device
    decode : callable, optional
        ``decode(tokens (n, S, 4) int64) -> (n, S, 6) int64`` bins, in place
        of the autoencoder's decoder.
    window : int, optional
        Decode only the last ``window`` code segments (None: all so far). The
        decoder's attention is local: on the shipped checkpoint's test houses
        64 gives the bins of the whole prefix as often (91 % exact at lag 8)
        in half the time.

    Notes
    -----
    A vertex code pair keeps the coordinates it was first decoded with (its
    first segment's), as in training a vertex has one position. Rows whose
    code segments number the same are decoded together, so a row's bins do
    not depend on the others'.
    """

    def __init__(self, ae, lag: int, marker_base: int | None = None, device="cpu", decode=None,
                 window: int | None = 64):
        if decode is None:
            decode = ae.decode_all
        self.decode, self.lag, self.marker_base, self.device = decode, int(lag), marker_base, device
        self.window = None if window is None else max(int(window), self.lag + 1)
        self.start(0)

    def start(self, batch: int) -> None:
        """Forget every sequence; ``batch`` new empty ones."""
        self.codes: list[list[np.ndarray]] = [[] for _ in range(batch)]
        self.decoded: list[list[np.ndarray]] = [[] for _ in range(batch)]
        self.seen: list[dict[tuple[int, int], np.ndarray]] = [{} for _ in range(batch)]

    def read(self, segment: torch.Tensor, live: torch.Tensor | None = None) -> torch.Tensor:
        """The coordinates of one complete segment per sequence.

        Parameters
        ----------
        segment : (B, 4) int64
            Its tokens.
        live : (B,) bool, optional
            Sequences still running (an ended one reads -1 and keeps no segment).

        Returns
        -------
        (B, 12) int64
            *now* and *delayed* (:func:`sequence_coords`), -1 for a marker or an ended sequence.
        """
        seg = segment.detach().cpu().numpy().astype(np.int64)
        B = len(seg)
        alive = np.ones(B, bool) if live is None else live.detach().cpu().numpy().astype(bool)
        out = np.full((B, 12), NONE, np.int64)
        rows = []
        for b in range(B):
            if not alive[b] or (self.marker_base is not None and seg[b, 0] >= self.marker_base):
                continue
            self.codes[b].append(seg[b])
            rows.append(b)
        by_length: dict[int, list[int]] = {}
        for b in rows:
            if len(self.codes[b]) > self.lag:
                by_length.setdefault(len(self.codes[b]), []).append(b)
        for n, group in by_length.items():
            first = 0 if self.window is None else max(0, n - self.window)
            tokens = torch.as_tensor(np.stack([np.stack(self.codes[b][first:]) for b in group]), device=self.device)
            bins = self.decode(tokens)[:, n - 1 - self.lag - first].cpu().numpy().astype(np.int64)  # (rows, 6)
            for b, x in zip(group, bins):
                self.decoded[b].append(x)
                old = self.codes[b][n - 1 - self.lag]
                for k, p in enumerate(_pairs(old)):
                    self.seen[b].setdefault(p, x[3 * k: 3 * k + 3])
        for b in rows:
            for k, p in enumerate(_pairs(seg[b])):
                if p in self.seen[b]:
                    out[b, 3 * k: 3 * k + 3] = self.seen[b][p]
            c = len(self.codes[b]) - 1
            if c >= self.lag:
                out[b, 6:] = self.decoded[b][c - self.lag]
        return torch.from_numpy(out).to(segment.device)


def _pairs(segment: np.ndarray) -> list[tuple[int, int]]:
    """A code segment's two vertex code pairs."""
    return [(int(segment[0]), int(segment[1])), (int(segment[2]), int(segment[3]))]
