"""Geometry in the sequence (transformer.geometry_input): the coordinates the
transformer reads when sampling are those it reads in training for the same
sequence (lags, repeated and colliding vertex codes, markers); the step API,
cached and uncached, equals the training forward with coordinates, with and
without markers and a condition; the switch off (or a fresh, zero projection)
is the paper's model; a run trains, samples and scores end to end; the config
round-trips through checkpoints and the shipped checkpoints still load."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from housewire_data.format.dataset import read_dataset
from housewire_model.conditioning import default_vocab
from housewire_model.config import ModelConfig, load_config, preset
from housewire_model.data import collate
from housewire_model.geometry import DecodedGeometry, fourier_features, sequence_coords
from housewire_model.roomtokens import insert_markers
from housewire_model.sampling import sample_tokens
from housewire_model.transformer import TOKENS_PER_SEGMENT, build_transformer

from tests.helpers import assert_cache_samples_the_same, assert_steps_follow_the_teacher

K = 64
CHECKPOINTS = Path(__file__).resolve().parents[2] / "checkpoints"


def _vertex_tokens(house, collide: bool = False) -> torch.Tensor:
    """Code segments (1, L, 4) naming each vertex by its own code pair; with
    ``collide``, vertices 0 and 5 share one (as a code collision would)."""
    v = np.arange(len(house.vertices))
    if collide:
        v[5] = 0
    pair = np.stack([v % K, v // K], 1)
    return torch.from_numpy(pair[np.asarray(house.lines, np.int64)].reshape(1, -1, 4))


def _read_all(reader, seq: torch.Tensor) -> torch.Tensor:
    """What the reader gives at each complete segment of a sequence (1, S, 4): (1, S, 12)."""
    reader.start(1)
    return torch.stack([reader.read(seq[:, s]) for s in range(seq.shape[1])], 1)


@pytest.mark.parametrize("lag", [0, 3, 8])
@pytest.mark.parametrize("markers", [False, True])
def test_sampling_reads_the_coordinates_training_reads(tiny_dataset, lag, markers):
    house = read_dataset(tiny_dataset, "train")[0]
    batch = collate([house], 128, room_tokens=True)
    tokens = _vertex_tokens(house, collide=True)
    starts = batch.room_start if markers else None
    train = sequence_coords(tokens, batch.bins, batch.mask, lag, starts)
    seq = insert_markers(tokens, batch.mask, batch.room_start, K + 1)[0] if markers else tokens
    assert train.shape == (1, seq.shape[1], 12)
    # the sampler's reader, its decoder giving back the house's own bins of the code segments so far
    bins = batch.bins

    def own(t):
        return bins[:, : t.shape[1]].expand(t.shape[0], -1, -1)

    read = _read_all(DecodedGeometry(None, lag, K + 1 if markers else None, decode=own, window=None), seq)
    assert torch.equal(read, train)
    # delayed: segment c reads segment c - lag's endpoints; markers read nothing
    code = (seq[0, :, 0] <= K).numpy()
    assert (train[0, ~code] == -1).all()
    L = len(house.lines)
    assert torch.equal(train[0, code][lag:, 6:], bins[0, : L - lag]) and (train[0, code][:lag, 6:] == -1).all()
    # now: a vertex's position once its code pair first appeared lag or more segments before
    # (the colliding vertex 5 reads vertex 0's first position, as sampling does)
    now = train[0, code][:, :6].reshape(L, 2, 3)
    first = {}
    for s, line in enumerate(np.asarray(house.lines, np.int64)):
        for k, v in enumerate(line):
            f, kf = first.setdefault(0 if v == 5 else int(v), (s, k))
            expect = bins[0, f, 3 * kf: 3 * kf + 3] if f <= s - lag else torch.full((3,), -1)
            assert torch.equal(now[s, k], expect), (s, k)
    assert (now >= 0).any() and bool((now < 0).any()) == (lag > 0)  # lag 0: every position at once


def test_decoded_coordinates_come_from_the_segments_after_them_too(tiny_dataset):
    """With the autoencoder's own decoder (random weights): segment c - lag is
    decoded from the code segments c - window + 1 .. c, the same bins as decoding them at once."""
    from housewire_model.autoencoder import SegmentAutoencoder

    cfg = preset("tiny").autoencoder
    cfg.codebook_size = K
    torch.manual_seed(0)
    ae = SegmentAutoencoder(cfg).eval()
    house = read_dataset(tiny_dataset, "train")[0]
    tokens = _vertex_tokens(house)[:, :16]
    lag = 4
    read = _read_all(DecodedGeometry(ae, lag, window=None), tokens)
    for c in (lag, 10, 15):
        whole = ae.decode_tokens(tokens[:, : c + 1], torch.ones(1, c + 1, dtype=torch.bool))
        assert torch.equal(read[0, c, 6:], whole[0, c - lag])
    read = _read_all(DecodedGeometry(ae, lag, window=6), tokens)
    for c in (6, 10, 15):
        part = ae.decode_tokens(tokens[:, c - 5: c + 1], torch.ones(1, 6, dtype=torch.bool))
        assert torch.equal(read[0, c, 6:], part[0, 5 - lag])


def _model(conditional: bool = False, lag: int = 2, geometry: bool = True, fresh: bool = False):
    cfg = preset("small").transformer
    cfg.fine_context, cfg.geometry_input, cfg.geometry_lag = 3, geometry, lag
    sizes = codes = ()
    if conditional:
        cfg.conditional = cfg.room_tokens = cfg.remaining_counts = True
        sizes, codes = default_vocab().sizes, default_vocab().room_codes()
    torch.manual_seed(0)
    m = build_transformer(cfg, K, sizes, codes).eval()
    torch.manual_seed(1)
    with torch.no_grad():
        m.fine_position.normal_()
        if conditional:
            m.to_logits.bias[m.marker_base:] += 2.0
            m.left.weight.normal_()
            m.left_fine.weight.normal_()
        if geometry and not fresh:  # zero at the start of training: here, make them matter
            m.geo.project.weight.normal_()
            m.geo_delayed.project.weight.normal_()
    return m


def _sequence(m, conditional: bool):
    g = torch.Generator().manual_seed(1)
    tokens = torch.randint(0, K, (2, 6, TOKENS_PER_SEGMENT), generator=g)
    coords = torch.randint(-1, 128, (2, 6, 12), generator=g)
    if conditional:
        tokens[0, 1], tokens[1, 3] = m.marker_base + 1, m.marker_base + 3
    return tokens, coords


def _condition(m, conditional):
    if not conditional:
        return None
    from housewire_data.condition import Condition

    return torch.from_numpy(np.stack([default_vocab().encode(Condition({"bedroom": 3}, roof="gable"))] * 2))


@pytest.mark.parametrize("cache", [True, False])
@pytest.mark.parametrize("conditional", [False, True])
def test_step_logits_equal_the_training_forward_with_coordinates(cache, conditional):
    m = _model(conditional)
    tokens, coords = _sequence(m, conditional)
    cond = _condition(m, conditional)
    S = tokens.shape[1]
    seen = {}
    hook = m.to_logits.register_forward_hook(lambda mod, i, o: seen.setdefault("x", o))
    with torch.no_grad():
        m(tokens, torch.ones(2, S, dtype=torch.bool), cond, coords=coords)
        hook.remove()
        teacher = seen["x"].reshape(2, S + 1, TOKENS_PER_SEGMENT, -1).reshape(2, (S + 1) * 4, -1)[:, : S * 4 + 1]
        assert_steps_follow_the_teacher(m, m.init_state(2, "cpu", cond), teacher, tokens.reshape(2, -1), cache,
                                        TOKENS_PER_SEGMENT, coords)
        # the coordinates matter: others give other logits
        other = m(tokens, torch.ones(2, S, dtype=torch.bool), cond, coords=coords.flip(1))
        again = m(tokens, torch.ones(2, S, dtype=torch.bool), cond, coords=coords)
    assert not torch.allclose(other.loss, again.loss)


def test_the_switch_off_and_a_fresh_projection_are_the_papers_model():
    off, fresh, trained = _model(geometry=False), _model(fresh=True), _model()
    assert not any("geo" in k for k in off.state_dict())  # off: no parameter of its own, the old checkpoints' keys
    shared = {k: v for k, v in fresh.state_dict().items() if "geo" not in k}
    assert all(torch.equal(v, off.state_dict()[k]) for k, v in shared.items())  # built last: the same draws
    tokens, coords = _sequence(off, False)
    mask = torch.ones(2, tokens.shape[1], dtype=torch.bool)
    with torch.no_grad():
        base = off(tokens, mask).loss
        assert torch.equal(fresh(tokens, mask, coords=coords).loss, base)
        assert not torch.equal(trained(tokens, mask, coords=coords).loss, base)
    with pytest.raises(ValueError, match="coordinates"):
        fresh(tokens, mask)
    with pytest.raises(ValueError, match="reads no coordinates"):
        off(tokens, mask, coords=coords)


def test_fourier_features_of_unknown_coordinates_are_zero():
    f = fourier_features(torch.tensor([[0, 64, 127], [-1, 3, 3]]), 128, 3)
    assert f.shape == (2, 18) and (f[1] == 0).all()
    x = -1.0 + (torch.tensor([0, 64, 127]).float() + 0.5) / 64
    assert torch.allclose(f[0, :3], torch.sin(torch.pi * x[0] * torch.tensor([1.0, 2.0, 4.0])))


@pytest.mark.parametrize("conditional", [False, True])
def test_sampling_with_decoded_coordinates_is_the_same_with_and_without_the_cache(conditional):
    from housewire_model.autoencoder import SegmentAutoencoder

    cfg = preset("tiny").autoencoder
    cfg.codebook_size = K
    torch.manual_seed(0)
    ae = SegmentAutoencoder(cfg).eval()
    m = _model(conditional)
    runs = []
    for cache in (True, False):
        reader = DecodedGeometry(ae, m.cfg.geometry_lag, m.marker_base if conditional else None)
        g = torch.Generator().manual_seed(7)
        runs.append(sample_tokens(m, 2, g, top_k=20, max_segments=12, min_segments=12, cache=cache,
                                  condition=_condition(m, conditional), geometry=reader))
    for a, b in zip(*runs):
        assert len(a) == 12 and np.array_equal(a, b)
    with pytest.raises(ValueError, match="geometry reader"):
        sample_tokens(m, 1, torch.Generator().manual_seed(0), max_segments=2)


def test_a_geometry_run_trains_samples_and_is_scored_and_its_config_round_trips(tiny_dataset, tmp_path):
    from housewire_model.checkpoint import build_models, load_checkpoint
    from housewire_model.heldout import heldout_loss
    from housewire_model.train import train

    cfg = load_config("tiny", {"train_autoencoder.steps": 3, "train_transformer.steps": 3, "transformer.max_segments": 400,
                               "transformer.geometry_input": True, "transformer.geometry_lag": 4,
                               "train_autoencoder.augment": False, "train_transformer.augment": False})
    assert ModelConfig.from_dict(cfg.to_dict()) == cfg
    train(tiny_dataset, tmp_path / "run", cfg, device="cpu", progress=False)
    ck = load_checkpoint(tmp_path / "run" / "transformer" / "last.pt", kind="transformer")
    got, ae, tf = build_models(ck)
    assert got.transformer.geometry_input and got.transformer.geometry_lag == 4 and tf.geometry
    assert tf.geo.project.weight.abs().sum() > 0  # it learned something in 3 steps
    held = heldout_loss(tmp_path / "run" / "transformer" / "last.pt", tiny_dataset, n=4)
    assert np.isfinite(held.loss) and held.houses == 4
    assert_cache_samples_the_same(tmp_path / "run", tmp_path)
    # a transformer checkpoint as the autoencoder: the one it carries, for a fresh transformer (the ablation's way)
    from housewire_model.train import train_transformer

    off = load_config("tiny", {"train_transformer.steps": 1, "transformer.max_segments": 400})
    train_transformer(tiny_dataset, tmp_path / "off", off, tmp_path / "run" / "transformer" / "last.pt", progress=False)
    fresh = load_checkpoint(tmp_path / "off" / "transformer" / "last.pt", kind="transformer")
    assert fresh["autoencoder"]["config"] == ck["autoencoder"]["config"]
    assert all(torch.equal(v, ck["autoencoder"]["state"][k]) for k, v in fresh["autoencoder"]["state"].items())
    assert not fresh["config"]["transformer"]["geometry_input"]


@pytest.mark.parametrize("name", ["synthetic-small.pt", "synthetic-small-conditional.pt"])
def test_the_shipped_checkpoints_load_without_the_geometry_input(name):
    from housewire_model.checkpoint import build_models, load_checkpoint

    ck = load_checkpoint(CHECKPOINTS / name, kind="transformer")
    assert "geometry_input" not in ck["config"]["transformer"]  # older than the option: it reads off
    cfg, ae, tf = build_models(ck)  # strict: no parameter missing or left over
    assert not cfg.transformer.geometry_input and not tf.geometry
    cond = None
    if tf.conditional:
        cond = torch.zeros(1, len(tf.condition_sizes), dtype=torch.long)
    seqs = sample_tokens(tf, 1, torch.Generator().manual_seed(0), top_k=12, max_segments=6, min_segments=6,
                         condition=cond)
    assert seqs[0].shape == (6, 4)
