"""Building blocks shared by the encoder and the decoder: a local attention
block (local-attention's windowed multi-head attention with a GLU
feed-forward) and a squeeze-excitation 1D ResNet block."""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["LocalAttentionBlock", "SEResBlock1d"]


class LocalAttentionBlock(nn.Module):
    """Pre-norm windowed self-attention (non-causal, looking one window back
    and one forward) and a GLU feed-forward, both residual.

    Parameters
    ----------
    dim : int
    window : int
        Window size in segments.
    heads, dim_head : int
    """

    def __init__(self, dim: int, window: int, heads: int, dim_head: int):
        super().__init__()
        from local_attention import LocalMHA
        from local_attention.transformer import FeedForward

        self.attn = LocalMHA(dim=dim, window_size=window, heads=heads, dim_head=dim_head, causal=False,
                             prenorm=True, look_backward=1, look_forward=1, use_rotary_pos_emb=True)
        self.ff = FeedForward(dim, mult=2)

    def forward(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """x : (B, L, dim); mask : (B, L) bool. Returns (B, L, dim)."""
        x = self.attn(x, mask=mask) + x
        x = self.ff(x) + x
        return x * mask[..., None]


class SEResBlock1d(nn.Module):
    """Two kernel-3 convolutions with group norm and SiLU, a squeeze-excitation
    gate over channels (the mean over valid positions), and a residual."""

    def __init__(self, dim: int, groups: int = 8, reduction: int = 4):
        super().__init__()
        g = groups if dim % groups == 0 else 1
        self.conv1 = nn.Conv1d(dim, dim, 3, padding=1)
        self.norm1 = nn.GroupNorm(g, dim)
        self.conv2 = nn.Conv1d(dim, dim, 3, padding=1)
        self.norm2 = nn.GroupNorm(g, dim)
        self.act = nn.SiLU()
        self.se = nn.Sequential(nn.Linear(dim, dim // reduction), nn.SiLU(), nn.Linear(dim // reduction, dim), nn.Sigmoid())

    def forward(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """x : (B, dim, L); mask : (B, L) bool. Returns (B, dim, L)."""
        m = mask[:, None, :].to(x.dtype)
        h = self.act(self.norm1(self.conv1(x * m)))
        h = self.norm2(self.conv2(h * m))
        pooled = (h * m).sum(-1) / m.sum(-1).clamp(min=1.0)
        h = h * self.se(pooled)[..., None]
        return self.act(h + x) * m
