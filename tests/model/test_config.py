"""Configs: presets, files, overrides, round trips, clear errors."""

from __future__ import annotations

import pytest

from housewire_data.format.errors import UsageError
from housewire_model.config import ModelConfig, apply_overrides, load_config, preset


def test_presets_and_round_trip():
    tiny, small, paper = preset("tiny"), preset("small"), preset("paper")
    assert tiny.name == "tiny" and small.name == "small" and paper.name == "paper"
    assert paper.autoencoder.codebook_size == 8192 and paper.autoencoder.sage_dims == (64, 128, 256, 256, 384)
    assert paper.transformer.dim == 512 and paper.transformer.coarse_depth == 12 and paper.transformer.max_segments == 400
    # small: the tiny autoencoder with 128 codes a level, the fine stage reading the previous 8 segments
    assert small.autoencoder.codebook_size == 128 and small.transformer.fine_context == 8
    assert small.transformer.rotary and not small.train_transformer.augment and small.train_transformer.snapshot_every
    assert tiny.transformer.fine_context == paper.transformer.fine_context == 0  # the paper's fine stage
    for cfg in (tiny, small, paper):
        assert cfg.autoencoder.commitment_weight == 1.0  # 0 collapses the codebook
        # issue 30's additions are off in every preset: the paper's model, and the shipped checkpoints' keys
        assert not cfg.transformer.geometry_input and cfg.transformer.vertex_head == 0.0
        assert not cfg.transformer.footprint_input
        again = ModelConfig.from_dict(cfg.to_dict())
        assert again.to_dict() == cfg.to_dict() and again == cfg


def test_overrides_coerce_types():
    cfg = apply_overrides(preset("tiny"), ["autoencoder.dim=96", "transformer.coarse_to_fine=false",
                                           "autoencoder.sage_dims=32,64,96", "train_autoencoder.lr=1e-3"])
    assert cfg.autoencoder.dim == 96 and cfg.transformer.coarse_to_fine is False
    assert cfg.autoencoder.sage_dims == (32, 64, 96) and cfg.train_autoencoder.lr == 1e-3


def test_toml_file_on_a_preset(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text('preset = "tiny"\n[autoencoder]\nquantizer = "vq"\n[train_transformer]\nsteps = 7\n')
    cfg = load_config(f, ["transformer.dim=64"])
    assert cfg.name == "tiny" and cfg.autoencoder.quantizer == "vq"
    assert cfg.train_transformer.steps == 7 and cfg.transformer.dim == 64
    assert cfg.autoencoder.codebook_size == preset("tiny").autoencoder.codebook_size


@pytest.mark.parametrize("bad, match", [
    (["autoencoder.nope=1"], "unknown config key 'autoencoder.nope'"),
    (["autoencoder.dim=1.5"], "autoencoder.dim: expected a int"),
    (["transformer.coarse_to_fine=maybe"], "expected true or false"),
    (["autoencoder.dim"], "expected KEY=VALUE"),
])
def test_bad_overrides_say_what_is_wrong(bad, match):
    with pytest.raises(UsageError, match=match):
        load_config("tiny", bad)


def test_bad_files(tmp_path):
    with pytest.raises(UsageError, match="no such config file"):
        load_config(tmp_path / "missing.toml")
    f = tmp_path / "broken.toml"
    f.write_text("[autoencoder\n")
    with pytest.raises(UsageError, match="broken.toml: not valid TOML"):
        load_config(f)
    g = tmp_path / "c.json"
    g.write_text("{}")
    with pytest.raises(UsageError, match="are .toml, .yaml or .yml"):
        load_config(g)
