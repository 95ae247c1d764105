"""The segment decoder: the two endpoint codes of each segment, local attention
blocks, a wide 1D convolution and squeeze-excitation ResNet blocks, then
``6 x n_bins`` logits (one distribution per endpoint coordinate).

With ``autoencoder.causal_decoder`` every layer is causal: segment ``s`` is
decoded from the codes of segments ``0 .. s`` alone, so a transformer's
sample can be decoded segment by segment as it is drawn, exactly as the whole
sequence decodes it (off: the paper's decoder, which reads both sides)."""

from __future__ import annotations

import torch
from torch import nn

from .blocks import CausalConv1d, LocalAttentionBlock, SEResBlock1d
from .config import AutoencoderConfig

__all__ = ["SegmentDecoder"]


class SegmentDecoder(nn.Module):
    def __init__(self, cfg: AutoencoderConfig):
        super().__init__()
        d = cfg.dim
        self.n_bins = cfg.n_bins
        self.project = nn.Linear(2 * d, d)
        self.causal = causal = cfg.causal_decoder
        self.attn = nn.ModuleList(
            LocalAttentionBlock(d, cfg.attn_window, cfg.attn_heads, cfg.attn_dim_head, causal=causal)
            for _ in range(cfg.decoder_attn_depth)
        )
        self.conv = (CausalConv1d(d, d, cfg.conv_kernel) if causal
                     else nn.Conv1d(d, d, cfg.conv_kernel, padding=cfg.conv_kernel // 2))
        self.blocks = nn.ModuleList(SEResBlock1d(d, causal=causal) for _ in range(cfg.resnet_blocks))
        self.to_logits = nn.Linear(d, 6 * cfg.n_bins)

    def forward(self, codes: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """codes (B, L, 2, dim), mask (B, L) to logits (B, L, 6, n_bins)."""
        B, L = mask.shape
        x = self.project(codes.reshape(B, L, -1)) * mask[..., None]
        for block in self.attn:
            x = block(x, mask)
        h = self.conv(x.transpose(1, 2))
        for block in self.blocks:
            h = block(h, mask)
        return self.to_logits(h.transpose(1, 2)).reshape(B, L, 6, self.n_bins)
