"""Building blocks shared by the encoder and the decoder: a local attention
block (local-attention's windowed multi-head attention with a GLU
feed-forward) and a squeeze-excitation 1D ResNet block, each also in a causal
form (position ``t`` reads positions ``<= t`` only: ``autoencoder.causal_decoder``)."""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["LocalAttentionBlock", "SEResBlock1d", "CausalConv1d"]


class LocalAttentionBlock(nn.Module):
    """Pre-norm windowed self-attention (non-causal, looking one window back
    and one forward) and a GLU feed-forward, both residual.

    Parameters
    ----------
    dim : int
    window : int
        Window size in segments.
    heads, dim_head : int
    causal : bool
        Each position attends to itself and the positions before it only
        (its own window and the one before it).
    """

    def __init__(self, dim: int, window: int, heads: int, dim_head: int, causal: bool = False):
        super().__init__()
        from local_attention import LocalMHA
        from local_attention.transformer import FeedForward

        self.attn = LocalMHA(dim=dim, window_size=window, heads=heads, dim_head=dim_head, causal=causal,
                             prenorm=True, look_backward=1, look_forward=0 if causal else 1, use_rotary_pos_emb=True)
        self.ff = FeedForward(dim, mult=2)

    def forward(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """x : (B, L, dim); mask : (B, L) bool. Returns (B, L, dim)."""
        x = self.attn(x, mask=mask) + x
        x = self.ff(x) + x
        return x * mask[..., None]


class CausalConv1d(nn.Conv1d):
    """A 1D convolution padded on the left only: output ``t`` reads inputs
    ``t - kernel + 1 .. t``. (B, C, L) to (B, C_out, L)."""

    def __init__(self, in_channels: int, out_channels: int, kernel: int):
        super().__init__(in_channels, out_channels, kernel, padding=0)
        self.left = kernel - 1

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(nn.functional.pad(x, (self.left, 0)))


class _PositionGroupNorm(nn.Module):
    """Group norm over each position's channels alone (a causal block cannot
    pool statistics over the sequence): (B, C, L) to (B, C, L)."""

    def __init__(self, groups: int, dim: int, eps: float = 1e-5):
        super().__init__()
        self.groups, self.eps = groups, eps
        self.weight = nn.Parameter(torch.ones(dim))
        self.bias = nn.Parameter(torch.zeros(dim))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, C, L = x.shape
        h = x.reshape(B, self.groups, C // self.groups, L)
        h = (h - h.mean(2, keepdim=True)) / torch.sqrt(h.var(2, keepdim=True, unbiased=False) + self.eps)
        return h.reshape(B, C, L) * self.weight[:, None] + self.bias[:, None]


class SEResBlock1d(nn.Module):
    """Two kernel-3 convolutions with group norm and SiLU, a squeeze-excitation
    gate over channels (the mean over valid positions), and a residual.

    ``causal``: the convolutions padded on the left, the group norm over each
    position's channels, and the gate from the mean over the valid positions
    up to each one, so position ``t`` reads positions ``<= t`` only."""

    def __init__(self, dim: int, groups: int = 8, reduction: int = 4, causal: bool = False):
        super().__init__()
        g = groups if dim % groups == 0 else 1
        self.causal = causal
        conv = (lambda: CausalConv1d(dim, dim, 3)) if causal else (lambda: nn.Conv1d(dim, dim, 3, padding=1))
        norm = (lambda: _PositionGroupNorm(g, dim)) if causal else (lambda: nn.GroupNorm(g, dim))
        self.conv1, self.norm1, self.conv2, self.norm2 = conv(), norm(), conv(), norm()
        self.act = nn.SiLU()
        self.se = nn.Sequential(nn.Linear(dim, dim // reduction), nn.SiLU(), nn.Linear(dim // reduction, dim), nn.Sigmoid())

    def forward(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """x : (B, dim, L); mask : (B, L) bool. Returns (B, dim, L)."""
        m = mask[:, None, :].to(x.dtype)
        h = self.act(self.norm1(self.conv1(x * m)))
        h = self.norm2(self.conv2(h * m))
        if self.causal:  # (B, dim, L): the running mean over the valid positions so far
            pooled = (h * m).cumsum(-1) / m.cumsum(-1).clamp(min=1.0)
            h = h * self.se(pooled.transpose(1, 2)).transpose(1, 2)
        else:
            pooled = (h * m).sum(-1) / m.sum(-1).clamp(min=1.0)
            h = h * self.se(pooled)[..., None]
        return self.act(h + x) * m
