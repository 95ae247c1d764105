"""What a transformer reads beside its tokens, in training: the geometry input's coordinates
(:mod:`~housewire_model.geometry`), then the exterior's box (:mod:`~housewire_model.footprint`), as the
columns of one ``coords`` array (``CoarseToFineTransformer.coord_width``). The sampler reads the same
columns from :class:`~housewire_model.geometry.DecodedGeometry` and
:class:`~housewire_model.footprint.DecodedFootprint`, in that order."""

from __future__ import annotations

import torch

from .footprint import footprint_coords
from .geometry import sequence_coords

__all__ = ["training_coords"]


def training_coords(cfg, ae, tokens: torch.Tensor, bins: torch.Tensor, mask: torch.Tensor,
                    starts: torch.Tensor | None = None) -> torch.Tensor | None:
    """What a transformer of config ``cfg`` reads in training, aligned with its token batch: the geometry
    input's coordinates (:func:`~housewire_model.geometry.sequence_coords`: the house's own, or with
    ``geometry_decoded`` those its codes decode to, as the sampler decodes them), then the exterior's
    decoded box (:func:`~housewire_model.footprint.footprint_coords`); None when it reads none.

    Parameters
    ----------
    cfg : TransformerConfig
    ae : SegmentAutoencoder
        Decodes the exterior's box (``footprint_input``) and, with ``geometry_decoded``, the positions.
    tokens, bins, mask : (B, L, 4), (B, L, 6), (B, L)
        Code segments, the houses' own bins, real segments.
    starts : (B, L) int64, optional
        For a model with room-type tokens (``SegmentBatch.room_start``).

    Returns
    -------
    (B, S, K) int64 or None
    """
    parts = []
    if cfg.geometry_input:
        if cfg.geometry_decoded:  # padding decodes to something, and sequence_coords masks it
            device = next(ae.parameters()).device
            bins = ae.decode_tokens(tokens.to(device), mask.to(device)).to(tokens.device)
        parts.append(sequence_coords(tokens, bins, mask, cfg.geometry_lag, starts))
    if cfg.footprint_input:
        parts.append(footprint_coords(tokens, mask, ae.decode_all, starts))
    return torch.cat(parts, dim=-1) if parts else None
