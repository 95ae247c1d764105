"""A transformer's teacher-forced loss on houses it was not trained on.

The training log holds the loss on training batches only; the same loss on
a held-out split (the test split, or another dataset's) shows when a run
starts to memorize its houses instead of learning the distribution: the
training loss keeps falling while this one turns up. A conditional model
reads each house's own condition (every attribute known), a model with
room-type tokens the house's markers, as in training.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["HeldOut", "heldout_loss"]


@dataclass
class HeldOut:
    """The mean loss and next-token accuracy over ``houses`` houses.

    Attributes
    ----------
    loss : float
        Cross-entropy (nats) per target token, end tokens included.
    accuracy : float
        Next-token accuracy over the same targets, in [0, 1].
    houses : int
        Houses scored (those the model's sequence length holds).
    left_out : int
        Houses of the split too long for the model.
    """

    loss: float
    accuracy: float
    houses: int
    left_out: int


def heldout_loss(checkpoint: str | Path, dataset: str | Path, split: str = "test", n: int | None = None,
                 batch: int = 8, device="cpu", free: bool = False) -> HeldOut:
    """Teacher-forced loss of a 3dwire or meshgpt transformer checkpoint on a dataset split.

    Parameters
    ----------
    checkpoint : path
        A transformer checkpoint (a run's ``last.pt`` or snapshot, or a packed one).
    dataset : path
        A format v1 dataset.
    split : str
    n : int, optional
        Score the first ``n`` houses of the split (None: all).
    batch : int
        Houses per forward pass; the result does not depend on it beyond
        float rounding (batches are weighted by their target tokens).
    device : str
    free : bool
        A conditional checkpoint: every slot of the condition free (the
        unconditional path). The gap to the loss with each house's own
        condition is what the condition tells the model, in nats a token.

    Returns
    -------
    HeldOut
    """
    import torch

    from housewire_data.format.order import apply_order

    from .checkpoint import build_models, load_checkpoint
    from .conditioning import ConditionVocab, house_values
    from .data import collate
    from .coords import training_coords
    from .roomtokens import insert_markers
    from .train import _training_set

    ck = load_checkpoint(checkpoint, kind="transformer")
    cfg, ae, tf = build_models(ck, device)
    order = ck.get("segment_order", cfg.order)
    houses, left_out = _training_set(cfg, Path(dataset), split)  # what fits the model, markers counted
    count = len(houses) if n is None else min(n, len(houses))
    vocab = ConditionVocab.from_dict(ck["condition_vocab"]) if ck.get("condition_vocab") else None
    markers = bool(getattr(tf, "markers", 0))
    total = correct = targets = 0.0
    with torch.no_grad():
        for s in range(0, count, batch):
            hs = [houses[i] if houses.segment_order == order else apply_order(houses[i], order)
                  for i in range(s, min(count, s + batch))]
            b = collate(hs, ae.cfg.n_bins, room_tokens=markers).to(device)
            tokens, mask = ae.tokens(b), b.mask
            coords = training_coords(tf.cfg, ae, tokens, b.bins, mask, b.room_start if markers else None)
            extra = {} if coords is None else {"coords": coords}  # as in training
            if markers:
                tokens, mask = insert_markers(tokens, mask, b.room_start, tf.marker_base)
            cond = None if vocab is None else torch.from_numpy(house_values(hs, vocab)).to(device)
            if cond is not None and free:
                cond = torch.zeros_like(cond)
            out = tf(tokens, mask, **extra) if cond is None else tf(tokens, mask, cond, **extra)
            k = float(mask.sum()) * tokens.shape[-1] + len(hs)  # every real token, and one end token a row
            total += float(out.loss) * k
            correct += float(out.accuracy) * k
            targets += k
    if not targets:
        return HeldOut(float("nan"), float("nan"), 0, left_out)
    return HeldOut(float(np.float64(total / targets)), correct / targets, count, left_out)
