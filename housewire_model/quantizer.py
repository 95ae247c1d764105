"""Per-vertex quantization: each segment proposes a vector for each of its two
endpoints, the proposals are averaged per vertex, and the vertex vectors are
quantized by residual lookup-free quantization (vector-quantize-pytorch's
``ResidualLFQ``, Yu et al. 2023) with 2 quantizers, or residual VQ for the
ablation. Codes are then gathered back to segments."""

from __future__ import annotations

import torch
from torch import nn

from .config import AutoencoderConfig

__all__ = ["VertexQuantizer"]


class VertexQuantizer(nn.Module):
    def __init__(self, cfg: AutoencoderConfig):
        super().__init__()
        self.dim = cfg.dim
        self.to_vertex = nn.Linear(cfg.dim, 2 * cfg.dim)
        self.kind = cfg.quantizer
        if cfg.quantizer == "lfq":
            from vector_quantize_pytorch import ResidualLFQ

            self.rq = ResidualLFQ(dim=cfg.dim, num_quantizers=cfg.num_quantizers, codebook_size=cfg.codebook_size,
                                  commitment_loss_weight=cfg.commitment_weight, entropy_loss_weight=cfg.entropy_weight)
        elif cfg.quantizer == "vq":
            from vector_quantize_pytorch import ResidualVQ

            self.rq = ResidualVQ(dim=cfg.dim, num_quantizers=cfg.num_quantizers, codebook_size=cfg.codebook_size,
                                 commitment_weight=cfg.commitment_weight)
        else:
            raise ValueError(f"unknown quantizer {cfg.quantizer!r} (lfq or vq)")

    def vertex_vectors(self, x: torch.Tensor, vertex_index: torch.Tensor, mask: torch.Tensor, n_vertices: int) -> torch.Tensor:
        """The mean of the endpoint proposals of each vertex.

        x : (B, L, dim); vertex_index : (B, L, 2); mask : (B, L). Returns (n_vertices, dim).
        """
        prop = self.to_vertex(x).reshape(*x.shape[:2], 2, self.dim)[mask]  # (S, 2, dim)
        idx = vertex_index[mask].reshape(-1)
        total = torch.zeros(n_vertices, self.dim, dtype=prop.dtype, device=prop.device)
        total.index_add_(0, idx, prop.reshape(-1, self.dim))
        count = torch.bincount(idx, minlength=n_vertices).clamp(min=1).to(prop.dtype)
        return total / count[:, None]

    def forward(self, x: torch.Tensor, vertex_index: torch.Tensor, mask: torch.Tensor, n_vertices: int):
        """Quantize.

        Returns
        -------
        codes : (B, L, 2, dim)
            The quantized vector of each segment endpoint (zero at padding).
        indices : (B, L, 2, Q) int64
            Code indices per endpoint and quantizer level.
        aux : scalar tensor
            The quantizer's auxiliary loss (commitment, plus entropy for LFQ).
        """
        v = self.vertex_vectors(x, vertex_index, mask, n_vertices)
        quantized, idx, aux = self.rq(v[None])
        quantized, idx = quantized[0], idx[0]
        m = mask[..., None, None]
        codes = quantized[vertex_index] * m
        indices = idx[vertex_index] * m
        return codes, indices, aux.sum()

    def codes_from_indices(self, indices: torch.Tensor) -> torch.Tensor:
        """indices (..., Q) int64 to quantized vectors (..., dim)."""
        shape = indices.shape
        flat = indices.reshape(1, -1, shape[-1])
        out = self.rq.get_output_from_indices(flat)
        return out.reshape(*shape[:-1], self.dim)
