"""The segment autoencoder: graph encoder, per-vertex residual quantizer,
segment decoder; trained with a blurred cross-entropy on coordinate bins
plus the quantizer's auxiliary loss."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from .config import AutoencoderConfig
from .data import SegmentBatch
from .decoder import SegmentDecoder
from .encoder import GraphEncoder
from .quantizer import VertexQuantizer

__all__ = ["AutoencoderOutput", "SegmentAutoencoder", "blurred_cross_entropy", "segment_tokens", "tokens_to_indices"]


@dataclass
class AutoencoderOutput:
    loss: torch.Tensor  # scalar: ce + aux_weight * aux
    ce: torch.Tensor
    aux: torch.Tensor
    logits: torch.Tensor  # (B, L, 6, n_bins)
    indices: torch.Tensor  # (B, L, 2, Q)


def blurred_cross_entropy(logits: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, sigma: float) -> torch.Tensor:
    """Mean over real segments and coordinates of ``-sum_k w_k log p_k``, with
    ``w`` a Gaussian of ``sigma`` bins around the target bin, normalized.

    logits (B, L, 6, n), target (B, L, 6) int64, mask (B, L) bool.
    """
    w = _blur_table(logits.shape[-1], float(sigma), logits.dtype, logits.device)[target]  # (B, L, 6, n)
    nll = -(w * F.log_softmax(logits.float(), dim=-1)).sum(-1)  # (B, L, 6)
    m = mask[..., None].expand_as(nll).to(nll.dtype)
    return (nll * m).sum() / m.sum().clamp(min=1.0)


@functools.lru_cache(maxsize=8)
def _blur_table(n: int, sigma: float, dtype: torch.dtype, device: torch.device) -> torch.Tensor:
    """(n, n): row ``t`` the normalized Gaussian of ``sigma`` bins round bin ``t`` (one-hot for 0), looked up
    per target instead of computed per coordinate."""
    k = torch.arange(n, device=device, dtype=dtype)
    t = k[:, None]
    w = torch.exp(-((k - t) ** 2) / (2 * sigma**2)) if sigma > 0 else torch.eye(n, device=device, dtype=dtype)
    return w / w.sum(-1, keepdim=True)


def segment_tokens(indices: torch.Tensor) -> torch.Tensor:
    """Per-endpoint code indices (B, L, 2, Q) to transformer tokens (B, L, 2Q):
    ``[v0 level 0, v0 level 1, v1 level 0, v1 level 1]`` for Q = 2."""
    return indices.reshape(*indices.shape[:2], -1)


def tokens_to_indices(tokens: torch.Tensor, num_quantizers: int) -> torch.Tensor:
    """The inverse of :func:`segment_tokens`: (B, L, 2Q) to (B, L, 2, Q)."""
    return tokens.reshape(*tokens.shape[:2], 2, num_quantizers)


class SegmentAutoencoder(nn.Module):
    """Parameters
    ----------
    cfg : AutoencoderConfig
    """

    def __init__(self, cfg: AutoencoderConfig):
        super().__init__()
        self.cfg = cfg
        self.encoder = GraphEncoder(cfg)
        self.quantizer = VertexQuantizer(cfg)
        self.decoder = SegmentDecoder(cfg)

    @property
    def codebook_size(self) -> int:
        return self.cfg.codebook_size

    def encode(self, batch: SegmentBatch):
        """codes (B, L, 2, dim), indices (B, L, 2, Q), aux loss."""
        x = self.encoder(batch)
        return self.quantizer(x, batch.vertex_index, batch.mask, batch.n_vertices)

    def decode(self, codes: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Logits (B, L, 6, n_bins)."""
        return self.decoder(codes, mask)

    def forward(self, batch: SegmentBatch) -> AutoencoderOutput:
        codes, indices, aux = self.encode(batch)
        logits = self.decode(codes, batch.mask)
        ce = blurred_cross_entropy(logits, batch.bins, batch.mask, self.cfg.blur_sigma)
        return AutoencoderOutput(ce + self.cfg.aux_weight * aux, ce, aux, logits, indices)

    @torch.no_grad()
    def tokens(self, batch: SegmentBatch) -> torch.Tensor:
        """Transformer tokens of a batch (B, L, 2Q); padding rows are 0."""
        _, indices, _ = self.encode(batch)
        return segment_tokens(indices)

    @torch.no_grad()
    def decode_tokens(self, tokens: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Tokens (B, L, 2Q) to coordinate bins (B, L, 6) int64 (the argmax)."""
        idx = tokens_to_indices(tokens.clamp(0, self.codebook_size - 1), self.cfg.num_quantizers)
        codes = self.quantizer.codes_from_indices(idx) * mask[..., None, None]
        return self.decode(codes, mask).argmax(-1)

    @torch.no_grad()
    def decode_all(self, tokens: torch.Tensor) -> torch.Tensor:
        """:meth:`decode_tokens` of tokens (B, L, 2Q) that are all real segments (no padding), moved to the
        autoencoder's device: bins (B, L, 6) int64 there."""
        tokens = tokens.to(next(self.parameters()).device)
        return self.decode_tokens(tokens, torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device))


class ReconstructionTally:
    """Reconstruction over any number of batches: exact-bin accuracy
    (fraction of coordinates whose argmax bin is the target), mean vertex
    error (mean Euclidean distance between bin-centre endpoints and the true
    endpoints, normalized units), and codebook usage (distinct codes used
    over the codebook size, mean over quantizer levels)."""

    def __init__(self):
        self.exact = self.coords = self.endpoints = 0
        self.error = 0.0
        self.used: list[set] = []

    def add(self, out: AutoencoderOutput, batch: SegmentBatch) -> None:
        m = batch.mask
        pred = out.logits.argmax(-1)
        self.exact += int((pred == batch.bins)[m].sum())
        self.coords += int(m.sum()) * 6
        n = out.logits.shape[-1]
        centres = -1.0 + (pred.float() + 0.5) * 2.0 / n  # features.dequantize, in torch
        err = (centres - batch.coords).reshape(*m.shape, 2, 3).norm(dim=-1)[m]
        self.error += float(err.sum())
        self.endpoints += err.numel()
        idx = out.indices[m]  # (S, 2, Q)
        if not self.used:
            self.used = [set() for _ in range(idx.shape[-1])]
        for q, u in enumerate(self.used):
            u.update(idx[..., q].unique().tolist())

    def metrics(self, codebook_size: int) -> dict[str, float]:
        levels = max(len(self.used), 1)
        return {"exact_bins": self.exact / max(self.coords, 1), "vertex_error": self.error / max(self.endpoints, 1),
                "codebook_usage": sum(len(u) for u in self.used) / (levels * codebook_size)}


def reconstruction_metrics(out: AutoencoderOutput, batch: SegmentBatch, codebook_size: int) -> dict[str, float]:
    """:class:`ReconstructionTally` of one batch."""
    tally = ReconstructionTally()
    tally.add(out, batch)
    return tally.metrics(codebook_size)


__all__ += ["ReconstructionTally", "reconstruction_metrics"]
