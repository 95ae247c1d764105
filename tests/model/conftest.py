"""Model fixtures: 16 synthetic houses, and the tiny model trained on them
once per session (the autoencoder, then the transformer)."""

from __future__ import annotations

from pathlib import Path

import pytest

N_TRAIN = 16


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> Path:
    """A dataset of 16 train and 4 test houses built from synthetic plans."""
    from housewire_data.dataset_build import build_dataset
    from housewire_data.format import read_dataset, write_dataset
    from housewire_data.synth import synth_plans

    root = tmp_path_factory.mktemp("tinyds")
    synth_plans(24, root / "plans", seed=11, progress=False)
    build_dataset(root / "plans", root / "built", workers=1, progress=False)
    hs = read_dataset(root / "built")
    assert len(hs) >= N_TRAIN + 4
    out = root / "dataset"
    write_dataset(out, {"train": hs.select(range(N_TRAIN)), "test": hs.select(range(N_TRAIN, N_TRAIN + 4))})
    return out


def overfit_config(ae_steps: int = 250, tf_steps: int = 200):
    """The tiny preset with the rates and steps that memorize 16 houses."""
    from housewire_model.config import load_config

    return load_config("tiny", {
        "train_autoencoder.steps": ae_steps, "train_autoencoder.lr": 3e-3, "train_autoencoder.augment": False,
        "train_autoencoder.log_every": 10, "train_autoencoder.checkpoint_every": 10_000,
        "train_transformer.steps": tf_steps, "train_transformer.lr": 2e-3, "train_transformer.augment": False,
        "train_transformer.log_every": 10, "train_transformer.checkpoint_every": 10_000,
    })


@pytest.fixture(scope="session")
def trained_run(tiny_dataset, tmp_path_factory) -> Path:
    """runs/overfit with both stages trained to memorize the 16 houses."""
    from housewire_model.train import train

    out = tmp_path_factory.mktemp("run") / "overfit"
    train(tiny_dataset, out, overfit_config(), device="cpu", progress=False)
    return out
