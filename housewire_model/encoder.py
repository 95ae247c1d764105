"""The graph encoder: per-segment feature embeddings, SAGEConv layers on the
segment graph (torch_geometric), then local attention blocks."""

from __future__ import annotations

import math

import torch
from torch import nn

from .blocks import LocalAttentionBlock
from .config import AutoencoderConfig
from .data import SegmentBatch

__all__ = ["FeatureEmbedding", "GraphEncoder"]


def _bin(x: torch.Tensor, lo: float, hi: float, n: int) -> torch.Tensor:
    return ((x - lo) / (hi - lo) * n).floor().long().clamp(0, n - 1)


class FeatureEmbedding(nn.Module):
    """Embeds the features of reference-model-notes.md and projects them to
    ``cfg.dim``: 6 endpoint-coordinate bins, the length, the 3 direction
    components, the 3 midpoint coordinates, and the mean neighbour angle, each
    quantized to ``n_bins`` and embedded."""

    def __init__(self, cfg: AutoencoderConfig):
        super().__init__()
        n = cfg.n_bins
        self.n = n
        self.coord = nn.Embedding(n, cfg.coord_emb)
        self.length = nn.Embedding(n, cfg.length_emb)
        self.direction = nn.Embedding(n, cfg.direction_emb)
        self.midpoint = nn.Embedding(n, cfg.midpoint_emb)
        self.angle = nn.Embedding(n, cfg.angle_emb)
        width = 6 * cfg.coord_emb + cfg.length_emb + 3 * cfg.direction_emb + 3 * cfg.midpoint_emb + cfg.angle_emb
        self.project = nn.Linear(width, cfg.dim)

    def forward(self, batch: SegmentBatch) -> torch.Tensor:
        """(B, L, dim)."""
        n = self.n
        B, L = batch.mask.shape
        parts = [
            self.coord(batch.bins).reshape(B, L, -1),
            self.length(_bin(batch.length, 0.0, 2 * math.sqrt(3.0), n)),
            self.direction(_bin(batch.direction, -1.0, 1.0, n)).reshape(B, L, -1),
            self.midpoint(_bin(batch.midpoint, -1.0, 1.0, n)).reshape(B, L, -1),
            self.angle(_bin(batch.angle, 0.0, math.pi / 2, n)),
        ]
        return self.project(torch.cat(parts, dim=-1))


class GraphEncoder(nn.Module):
    """Features, SAGEConv layers (each followed by SiLU and layer norm) over the
    segment graph, a projection to ``cfg.dim``, and local attention blocks
    (none with ``encoder_attention = False``, the ablation)."""

    def __init__(self, cfg: AutoencoderConfig):
        super().__init__()
        from torch_geometric.nn import SAGEConv

        self.embed = FeatureEmbedding(cfg)
        dims = [cfg.dim, *cfg.sage_dims]
        self.convs = nn.ModuleList(SAGEConv(a, b, normalize=False) for a, b in zip(dims[:-1], dims[1:]))
        self.norms = nn.ModuleList(nn.LayerNorm(b) for b in dims[1:])
        self.act = nn.SiLU()
        self.project = nn.Linear(dims[-1], cfg.dim)
        depth = cfg.encoder_attn_depth if cfg.encoder_attention else 0
        self.attn = nn.ModuleList(
            LocalAttentionBlock(cfg.dim, cfg.attn_window, cfg.attn_heads, cfg.attn_dim_head) for _ in range(depth)
        )

    def forward(self, batch: SegmentBatch) -> torch.Tensor:
        """Per-segment encodings (B, L, dim), zero at padding."""
        x = self.embed(batch)
        B, L, _ = x.shape
        h = x.reshape(B * L, -1)
        for conv, norm in zip(self.convs, self.norms):
            h = norm(self.act(conv(h, batch.edge_index)))
        x = self.project(h).reshape(B, L, -1) * batch.mask[..., None]
        for block in self.attn:
            x = block(x, batch.mask)
        return x
