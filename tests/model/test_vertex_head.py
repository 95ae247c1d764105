"""The auxiliary vertex head (transformer.vertex_head): without it, or without
its targets, the loss is the paper's model's token loss for the same weights;
with them it adds the weighted cross-entropy of each segment's six endpoint
bins, read from the coarse output that predicts the segment, with markers and
padding ignored; its targets line up with the token batch, markers inserted;
and a run trains it, logs it and keeps the held-out loss the token loss."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from housewire_data.format.dataset import read_dataset
from housewire_model.conditioning import default_vocab
from housewire_model.config import load_config, preset
from housewire_model.data import collate
from housewire_model.geometry import segment_bins
from housewire_model.roomtokens import insert_markers
from housewire_model.transformer import TOKENS_PER_SEGMENT, build_transformer

K, NB = 64, 128


def _model(weight: float, conditional: bool = False):
    cfg = preset("small").transformer
    cfg.vertex_head = weight
    sizes = codes = ()
    if conditional:
        cfg.conditional = cfg.room_tokens = cfg.remaining_counts = True
        sizes, codes = default_vocab().sizes, default_vocab().room_codes()
    torch.manual_seed(0)
    return build_transformer(cfg, K, sizes, codes).eval()


def _batch(m, conditional: bool):
    g = torch.Generator().manual_seed(2)
    tokens = torch.randint(0, K, (2, 7, TOKENS_PER_SEGMENT), generator=g)
    bins = torch.randint(0, NB, (2, 7, 6), generator=g)
    mask = torch.ones(2, 7, dtype=torch.bool)
    mask[1, 5:] = False  # a shorter second row
    bins[1, 5:] = -1
    cond = None
    if conditional:
        tokens[0, 1], tokens[1, 3] = m.marker_base + 1, m.marker_base + 3
        bins[0, 1], bins[1, 3] = -1, -1  # markers have no position
        cond = torch.zeros(2, len(m.condition_sizes), dtype=torch.long)
    return tokens, mask, bins, cond


@pytest.mark.parametrize("conditional", [False, True])
def test_the_head_adds_its_weighted_cross_entropy_and_nothing_else(conditional):
    off, on = _model(0.0, conditional), _model(0.5, conditional)
    assert not any(k.startswith("vertex_head") for k in off.state_dict())  # the old checkpoints' keys
    shared = {k: v for k, v in on.state_dict().items() if not k.startswith("vertex_head")}
    assert all(torch.equal(v, off.state_dict()[k]) for k, v in shared.items())  # built last: the same draws
    tokens, mask, bins, cond = _batch(on, conditional)
    prev = {}
    on.vertex_head.register_forward_hook(lambda mod, i, o: prev.update(x=i[0]))  # returns None: the output stays
    with torch.no_grad():
        base = off(tokens, mask, cond)
        assert on(tokens, mask, cond).loss == base.loss  # no targets: the token loss alone (held-out losses)
        got = on(tokens, mask, cond, vertex_bins=bins)
        # by hand: the head reads the coarse output before each segment, one softmax over 128 bins per coordinate
        logp = torch.log_softmax(on.vertex_head(prev["x"]).reshape(2, 7, 6, NB), -1)
        real = bins >= 0
        assert real.sum() == 6 * (12 - 2 * conditional)  # markers and padding are ignored
        want = -logp.gather(-1, bins.clamp(min=0)[..., None])[..., 0][real].mean()
    assert got.accuracy == base.accuracy
    assert got.vertex_loss == pytest.approx(float(want), rel=1e-6)
    assert float(got.loss) == pytest.approx(float(base.loss) + 0.5 * float(want), rel=1e-6)
    # it predicts segment s from what came before s only: other tokens at segment 4 change no prediction up to
    # segment 4, and change the next one's
    other = tokens.clone()
    other[:, 4, :] = (other[:, 4, :] + 1) % K
    before = prev["x"].clone()
    with torch.no_grad():
        on(other, mask, cond, vertex_bins=bins)
    assert torch.allclose(prev["x"][:, :5], before[:, :5], atol=1e-6)
    assert not torch.allclose(prev["x"][:, 5], before[:, 5], atol=1e-3)
    with pytest.raises(ValueError, match="no vertex head"):
        off(tokens, mask, cond, vertex_bins=bins)
    with pytest.raises(ValueError, match="vertex_bins of shape"):
        on(tokens, mask, cond, vertex_bins=bins[:, :3])


def test_a_negative_weight_and_the_flat_ablation_are_refused():
    with pytest.raises(ValueError, match="a weight"):
        _model(-1.0)
    cfg = preset("tiny").transformer
    cfg.coarse_to_fine, cfg.vertex_head = False, 0.3
    with pytest.raises(ValueError, match="no vertex head"):
        build_transformer(cfg, K)


def test_targets_line_up_with_the_tokens_markers_inserted(tiny_dataset):
    hs = read_dataset(tiny_dataset, "train")
    batch = collate([hs[i] for i in range(3)], n_bins=NB, room_tokens=True)
    plain = segment_bins(batch.bins, batch.mask)
    assert torch.equal(plain[batch.mask], batch.bins[batch.mask]) and (plain[~batch.mask] == -1).all()
    with_markers = segment_bins(batch.bins, batch.mask, batch.room_start)
    codes = torch.arange(batch.mask.numel() * 4).reshape(*batch.mask.shape, 4)  # a token per slot, to follow
    tokens, mask = insert_markers(codes, batch.mask, batch.room_start, 10 ** 6)
    assert with_markers.shape[:2] == tokens.shape[:2]
    marker = tokens[..., 0] >= 10 ** 6
    assert marker.any() and (with_markers[marker] == -1).all() and (with_markers[~mask] == -1).all()
    seg = tokens[..., 0] // 4  # the flat index of the segment each real row came from
    real = mask & ~marker
    assert torch.equal(with_markers[real], batch.bins.reshape(-1, 6)[seg[real]])


def test_a_run_trains_the_head_logs_it_and_scores_the_token_loss(tiny_dataset, tmp_path):
    from housewire_model.checkpoint import build_models, load_checkpoint
    from housewire_model.heldout import heldout_loss
    from housewire_model.train import train
    from tests.helpers import log_rows

    cfg = load_config("tiny", {"train_autoencoder.steps": 2, "train_transformer.steps": 4, "train_transformer.log_every": 1,
                               "transformer.vertex_head": 0.25, "transformer.geometry_input": True,
                               "train_autoencoder.augment": False, "train_transformer.augment": False})
    train(tiny_dataset, tmp_path / "run", cfg, device="cpu", progress=False)
    rows = log_rows(tmp_path / "run" / "transformer" / "log.csv")
    v = [float(rows[s]["vertex_loss"]) for s in sorted(rows)]
    assert len(v) == 4 and all(np.isfinite(v)) and v[0] == pytest.approx(np.log(NB), rel=0.05)  # a fresh head: uniform
    ck = load_checkpoint(tmp_path / "run" / "transformer" / "last.pt", kind="transformer")
    got, _, tf = build_models(ck)
    assert got.transformer.vertex_head == 0.25 and tf.vertex_head.weight.shape == (6 * NB, got.transformer.dim)
    held = heldout_loss(tmp_path / "run" / "transformer" / "last.pt", tiny_dataset, n=4)
    assert np.isfinite(held.loss) and held.houses == 4
