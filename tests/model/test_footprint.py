"""The exterior's box in the sequence (transformer.footprint_input): the exterior is found as training and
sampling both find it; the box the sampler reads equals the one training reads for the same sequence (a real
decoder, with and without markers); the step API, cached and uncached, equals the training forward with the
box, alone and beside the geometry input; off, or a fresh projection, is the paper's model; a run from the
shipped checkpoint trains, samples and is scored."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from click.testing import CliRunner
from hwire.main import main

from housewire_data.format.dataset import read_dataset
from housewire_data.format.house import SEMANTIC_EXTERIOR
from housewire_data.format.order import apply_order
from housewire_model.autoencoder import SegmentAutoencoder
from housewire_model.config import preset
from housewire_model.data import collate
from housewire_model.footprint import DecodedFootprint, exterior_length, footprint_coords
from housewire_model.coords import training_coords
from housewire_model.roomtokens import insert_markers
from housewire_model.sampling import sample_tokens
from housewire_model.transformer import TOKENS_PER_SEGMENT, build_transformer

from tests.helpers import assert_steps_follow_the_teacher
from tests.model.test_inside import SHIPPED, _exact

K = 64


def _ae():
    cfg = preset("tiny").autoencoder
    cfg.codebook_size = K
    torch.manual_seed(0)
    return SegmentAutoencoder(cfg).eval()


def test_the_exterior_of_every_built_house_is_found(tiny_dataset):
    houses = read_dataset(tiny_dataset, "train")
    for i in range(8):
        house = apply_order(houses[i], "semantic")
        tokens, _ = _exact(house)
        assert exterior_length(tokens) == int(np.sum(house.semantic == SEMANTIC_EXTERIOR))


def test_the_box_of_an_exact_decoder_is_the_exterior_walls_box(tiny_dataset):
    house = apply_order(read_dataset(tiny_dataset, "train")[0], "semantic")
    tokens, decode = _exact(house)
    t = torch.from_numpy(tokens)[None]
    rows = footprint_coords(t, torch.ones(1, len(tokens), dtype=torch.bool), decode)[0]
    E = int(np.sum(house.semantic == SEMANTIC_EXTERIOR))
    bins = collate([house], 128).bins[0, :E].reshape(-1, 3)
    box = torch.cat([bins.min(0).values, bins.max(0).values])
    assert (rows[:E] == -1).all() and (rows[E:] == box).all()


@pytest.mark.parametrize("markers", [False, True])
def test_sampling_reads_the_box_training_reads(tiny_dataset, markers):
    ae = _ae()
    stored = read_dataset(tiny_dataset, "train")
    houses = [apply_order(stored[i], "semantic") for i in range(3)]
    batch = collate(houses, 128, room_tokens=True)
    with torch.no_grad():
        tokens = ae.tokens(batch)
    starts = batch.room_start if markers else None
    train = footprint_coords(tokens, batch.mask, ae.decode_all, starts)
    seq, mask = insert_markers(tokens, batch.mask, batch.room_start, K + 1) if markers else (tokens, batch.mask)
    reader = DecodedFootprint(ae.decode_all, K + 1 if markers else None)
    reader.start(len(houses))
    read = torch.stack([reader.read(seq[:, s], mask[:, s]) for s in range(seq.shape[1])], 1)
    assert torch.equal(read.masked_fill(~mask[..., None], -1), train)
    assert (train >= 0).any() and (train == -1).any()


def _model(footprint=True, geometry=False, fresh=False):
    cfg = preset("small").transformer
    cfg.fine_context, cfg.footprint_input, cfg.geometry_input, cfg.geometry_lag = 3, footprint, geometry, 2
    torch.manual_seed(0)
    m = build_transformer(cfg, K).eval()
    torch.manual_seed(1)
    with torch.no_grad():
        m.fine_position.normal_()
        if geometry:
            m.geo.project.weight.normal_()
            m.geo_delayed.project.weight.normal_()
        if footprint and not fresh:
            m.foot.project.weight.normal_()
    return m


@pytest.mark.parametrize("cache", [True, False])
@pytest.mark.parametrize("geometry", [False, True])
def test_step_logits_equal_the_training_forward_with_the_box(cache, geometry):
    m = _model(geometry=geometry)
    g = torch.Generator().manual_seed(1)
    S = 6
    tokens = torch.randint(0, K, (2, S, TOKENS_PER_SEGMENT), generator=g)
    coords = torch.randint(-1, 128, (2, S, m.coord_width), generator=g)
    assert m.coord_width == (18 if geometry else 6)
    seen = {}
    hook = m.to_logits.register_forward_hook(lambda mod, i, o: seen.setdefault("x", o))
    with torch.no_grad():
        m(tokens, torch.ones(2, S, dtype=torch.bool), coords=coords)
        hook.remove()
        teacher = seen["x"].reshape(2, S + 1, TOKENS_PER_SEGMENT, -1).reshape(2, (S + 1) * 4, -1)[:, : S * 4 + 1]
        assert_steps_follow_the_teacher(m, m.init_state(2, "cpu"), teacher, tokens.reshape(2, -1), cache,
                                        TOKENS_PER_SEGMENT, coords)
        # the box matters: another gives other logits
        other = coords.clone()
        other[..., -6:] = coords[..., -6:].flip(1)
        a = m(tokens, torch.ones(2, S, dtype=torch.bool), coords=other).loss
        b = m(tokens, torch.ones(2, S, dtype=torch.bool), coords=coords).loss
    assert not torch.allclose(a, b)


def test_the_switch_off_and_a_fresh_projection_are_the_papers_model():
    off, fresh, trained = _model(footprint=False), _model(fresh=True), _model()
    assert not any(k.startswith("foot") for k in off.state_dict())
    shared = {k: v for k, v in fresh.state_dict().items() if not k.startswith("foot")}
    assert shared.keys() == off.state_dict().keys()
    assert all(torch.equal(v, off.state_dict()[k]) for k, v in shared.items())  # built last: the same draws
    g = torch.Generator().manual_seed(2)
    tokens = torch.randint(0, K, (2, 5, TOKENS_PER_SEGMENT), generator=g)
    box = torch.randint(0, 128, (2, 5, 6), generator=g)
    mask = torch.ones(2, 5, dtype=torch.bool)
    with torch.no_grad():
        base = off(tokens, mask).loss
        assert torch.equal(fresh(tokens, mask, coords=box).loss, base)
        assert not torch.equal(trained(tokens, mask, coords=box).loss, base)
    with pytest.raises(ValueError, match="coordinates"):
        fresh(tokens, mask)


def test_sampling_with_the_box_is_the_same_with_and_without_the_cache():
    ae = _ae()
    m = _model()
    runs = []
    for cache in (True, False):
        g = torch.Generator().manual_seed(7)
        runs.append(sample_tokens(m, 2, g, top_k=20, max_segments=12, min_segments=12, cache=cache,
                                  geometry=DecodedFootprint(ae.decode_all)))
    for a, b in zip(*runs):
        assert len(a) == 12 and np.array_equal(a, b)


def test_a_footprint_run_from_the_shipped_checkpoint_trains_samples_and_is_scored(tiny_dataset, tmp_path):
    from housewire_model.checkpoint import build_models, load_checkpoint
    from housewire_model.heldout import heldout_loss

    out = tmp_path / "run"
    r = CliRunner().invoke(main, ["train", "transformer", "--data", str(tiny_dataset), "-o", str(out), "--init",
                                  str(SHIPPED), "--set", "transformer.footprint_input=true", "--steps", "2", "-q"])
    assert r.exit_code == 0, r.output
    ck = load_checkpoint(out / "transformer" / "last.pt")
    assert ck["config"]["transformer"]["footprint_input"] is True
    cfg, ae, tf = build_models(ck, "cpu")
    assert tf.footprint and tf.coord_width == 6
    assert np.isfinite(heldout_loss(out / "transformer" / "last.pt", tiny_dataset, "test", n=2).loss)
    # the training step reads the box of each house's tokens (what training_coords gives)
    b = collate([read_dataset(tiny_dataset, "train")[0]], ae.cfg.n_bins)
    tokens = ae.tokens(b)
    assert torch.equal(training_coords(tf.cfg, ae, tokens, b.bins, b.mask),
                       footprint_coords(tokens, b.mask, ae.decode_all))
    r = CliRunner().invoke(main, ["sample", "--checkpoint", str(out), "-n", "2", "--max-segments", "40", "-o",
                                  str(tmp_path / "s"), "-q"])
    assert r.exit_code == 0, r.output
    m = json.loads((tmp_path / "s" / "manifest.json").read_text())
    assert m["written"] + len(m["invalid"]) == 2
    r = CliRunner().invoke(main, ["sample", "--checkpoint", str(out), "-n", "1", "-o", str(tmp_path / "i"),
                                  "--inside", "1", "-q"])
    assert r.exit_code == 1 and "footprint_input" in r.output
