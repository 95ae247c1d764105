"""The shipped checkpoint (checkpoints/synthetic-small.pt): it loads on a CPU,
samples valid houses, and the same seed gives the same bytes."""

from pathlib import Path

import pytest

from housewire_data.validate import validate_path

CHECKPOINT = Path(__file__).resolve().parents[2] / "checkpoints" / "synthetic-small.pt"


@pytest.fixture(scope="module")
def packed():
    from housewire_model.checkpoint import load_checkpoint

    return load_checkpoint(CHECKPOINT, kind="transformer")


def test_it_is_the_small_preset_packed_with_its_provenance(packed):
    assert CHECKPOINT.stat().st_size <= 25 * 2**20
    assert packed["config"]["name"] == "small" and packed["weights"] == "float16" and "optimizer" not in packed
    params = packed["dataset_parameters"]
    # scripts/train_small.sh's third stage: 12,000 plans of seed 213, from the second stage (which started
    # from the first stage's step 3,000)
    assert params["parameters"]["seed"] == 213 and params["parameters"]["roof"] == "hip"
    assert params["parameters"]["order"] == "semantic" and params["counts"]["train"] >= 10000
    train = packed["training"]
    assert train["autoencoder"]["steps"] == packed["config"]["train_autoencoder"]["steps"]
    assert train["transformer"]["steps"] == packed["step"] == packed["config"]["train_transformer"]["steps"]
    assert "recipe" in packed["notes"] and "step 3000" in packed["notes"]["started_from"]


def test_it_samples_valid_houses_and_the_same_bytes_twice(tmp_path):
    from housewire_model.generate import sample_houses

    runs = []
    for name in ("a", "b"):
        r = sample_houses(CHECKPOINT, 4, tmp_path / name, seed=5, batch=4, device="cpu", progress=False)
        assert r.written >= 3, r.invalid  # the learned model: at least 3 of 4 sequences are houses
        assert validate_path(tmp_path / name) == []
        runs.append(sorted((tmp_path / name).glob("*.npz")))
    assert [p.name for p in runs[0]] == [p.name for p in runs[1]]
    for a, b in zip(*runs):
        assert a.read_bytes() == b.read_bytes()


CONDITIONAL = CHECKPOINT.with_name("synthetic-small-conditional.pt")


def test_the_conditional_checkpoint_counts_rooms_and_samples_capped_houses(tmp_path):
    from housewire_data.condition import Condition, house_condition
    from housewire_data.format.open import open_houses
    from housewire_model.checkpoint import load_checkpoint
    from housewire_model.generate import sample_houses

    ck = load_checkpoint(CONDITIONAL, kind="transformer")
    tc = ck["config"]["transformer"]
    assert tc["conditional"] and tc["room_tokens"] and tc["remaining_counts"] and ck["weights"] == "float16"
    asked = {"bedroom": 2, "bathroom": 1}
    r = sample_houses(CONDITIONAL, 3, tmp_path / "s", seed=0, batch=3, device="cpu", progress=False,
                      conditions=[Condition(asked, roof="gable")], cap_rooms=True)
    assert r.written >= 2 and validate_path(tmp_path / "s") == []
    hs = open_houses(tmp_path / "s")
    for i in range(len(hs)):
        rooms = house_condition(hs[i]).rooms
        assert all(rooms.get(c, 0) <= n for c, n in asked.items()), rooms
