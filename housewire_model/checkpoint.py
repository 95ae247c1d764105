"""Checkpoints: one ``.pt`` file per stage, written atomically.

Every checkpoint holds ``kind`` ("autoencoder" or "transformer"), ``step``,
the full ``config`` (:meth:`ModelConfig.to_dict`), the dataset
``format_version`` it was trained on, the training ``dataset`` path, the
model, optimizer and (autoencoder) EMA states. A transformer checkpoint also
carries the frozen EMA autoencoder it was trained on, so sampling needs one
file.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

from housewire_data import __version__
from housewire_data.errors import FormatError, ReadError, UsageError
from housewire_data.format import FORMAT_VERSION, atomic_write_bytes, check_version

__all__ = ["save_checkpoint", "load_checkpoint", "build_models"]


def save_checkpoint(path: str | os.PathLike, payload: dict[str, Any]) -> None:
    """Write ``payload`` (plus the format and package versions) atomically."""
    import torch

    data = {"format_version": FORMAT_VERSION, "housewire_version": __version__, **payload}
    buf = io.BytesIO()
    torch.save(data, buf)
    atomic_write_bytes(path, buf.getvalue())


def load_checkpoint(path: str | os.PathLike, kind: str | None = None, map_location="cpu") -> dict[str, Any]:
    """Read a checkpoint; with ``kind``, refuse one of another stage."""
    import pickle

    import torch

    path = Path(path)
    if not path.is_file():
        raise ReadError(f"{path}: no such checkpoint")
    try:
        ck = torch.load(path, map_location=map_location, weights_only=True)
    except (RuntimeError, pickle.UnpicklingError, EOFError, OSError) as e:
        raise FormatError(f"{path}: not a readable housewire checkpoint ({str(e).splitlines()[0]})") from None
    if not isinstance(ck, dict) or "kind" not in ck or "config" not in ck:
        raise FormatError(f"{path}: not a housewire checkpoint (no kind or config)")
    check_version(ck.get("format_version"), str(path))
    if kind is not None and ck["kind"] != kind:
        raise UsageError(f"{path}: a {ck['kind']} checkpoint, expected a {kind} checkpoint")
    return ck


def build_models(ck: dict[str, Any], device="cpu"):
    """The models of a checkpoint, in eval mode: ``(config, autoencoder, transformer)``,
    the transformer None for an autoencoder checkpoint. The autoencoder is the
    EMA one."""
    from .autoencoder import SegmentAutoencoder
    from .config import ModelConfig
    from .transformer import build_transformer

    if ck["kind"] == "transformer":
        ae_cfg = ModelConfig.from_dict(ck["autoencoder"]["config"])
        ae_state = ck["autoencoder"]["state"]
    else:
        ae_cfg = ModelConfig.from_dict(ck["config"])
        ae_state = ck["ema"] if ck.get("ema") else ck["model"]
    cfg = ModelConfig.from_dict(ck["config"])
    ae = SegmentAutoencoder(ae_cfg.autoencoder)
    ae.load_state_dict(ae_state)
    ae.to(device).eval()
    tf = None
    if ck["kind"] == "transformer":
        tf = build_transformer(cfg.transformer, ae_cfg.autoencoder.codebook_size)
        tf.load_state_dict(ck["model"])
        tf.to(device).eval()
    return cfg, ae, tf
