"""Training under DDP: disjoint shares of every batch; two processes through torchrun."""

from __future__ import annotations

import os
import subprocess
import sys

import torch

from housewire_model.checkpoint import load_checkpoint
from housewire_model.data import HouseLoader, load_training_houses


def test_ranks_take_disjoint_shares_of_each_batch(tiny_dataset):
    houses, _ = load_training_houses(tiny_dataset)
    one = HouseLoader(houses, 4, seed=2, augment=None)
    r0 = HouseLoader(houses, 2, seed=2, augment=None, rank=0, world=2)
    r1 = HouseLoader(houses, 2, seed=2, augment=None, rank=1, world=2)
    for step in range(6):
        # two ranks of 2 see exactly the houses one process of 4 sees, split in two
        assert r0.indices(step) + r1.indices(step) == one.indices(step)


def _boxes(path):
    """Eight boxes of equal size (13 segments, 10 vertices) at different offsets, as a train split."""
    from housewire_data.format.dataset import write_dataset
    from housewire_data.format.house import HouseSet
    from tests.helpers import box_house

    houses = [box_house(i, o) for i, o in enumerate((0.0, 0.07, -0.05, 0.12, -0.1, 0.03, 0.09, -0.02))]
    write_dataset(path, {"train": HouseSet.from_houses(houses, "semantic")})
    return path


def _torchrun(port: int, args: list[str], sets: list[str]):
    """``torchrun --nproc_per_node 2 -m hwire train ARGS`` on the CPU, every rank saving its state."""
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node", "2", "--master_port", str(port),
           "-m", "hwire", "train", *args, "-q", "--device", "cpu", *[a for s in sets for a in ("--set", s)]]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                       env={**os.environ, "HOUSEWIRE_EVERY_RANK_SAVES": "1"})
    assert r.returncode == 0, r.stdout + r.stderr
    return r


def _assert_states_close(a: dict, b: dict, atol: float, where: str) -> None:
    """Two state dicts of the same keys, floats within ``atol`` (0: equal), the rest equal."""
    assert a.keys() == b.keys(), where
    for k, v in a.items():
        if v.is_floating_point() and atol:
            assert torch.allclose(v, b[k], rtol=0, atol=atol), (where, k, (v - b[k]).abs().max())
        else:
            assert torch.equal(v, b[k]), (where, k)


def _assert_ranks_in_step(stage_dir, parts) -> dict:
    """Rank 1's own checkpoint holds exactly rank 0's weights (and optimizer moments): one model, not two."""
    ck = load_checkpoint(stage_dir / "last.pt")
    r1 = load_checkpoint(stage_dir / "last.rank1.pt")
    assert r1["rank"] == 1 and r1["step"] == ck["step"]
    for part in parts:
        _assert_states_close(_state(ck, part), _state(r1, part), 0, f"rank 1 {part}")
    for a, b in zip(ck["optimizer"]["state"].values(), r1["optimizer"]["state"].values(), strict=True):
        _assert_states_close(a, b, 0, "rank 1 optimizer")
    return ck


def _state(ck: dict, part: str) -> dict:
    """``ck[part]``, or ``ck["vertex"]["state"]`` for ``"vertex"`` (the segment checkpoint carries it)."""
    return ck["vertex"]["state"] if part == "vertex" else ck[part]


def test_torchrun_two_processes_train_as_one_on_the_global_batch(tmp_path):
    """Two processes of batch 2 (gradients averaged across them) end where one process of batch 4 on the same
    global batches ends: equal within float noise (1e-4; measured 2e-5), where a rank training alone on its
    share is 8e-3 away; and the two ranks hold the same weights, exactly. The houses have the same size, so the
    mean of the two shares' losses is the global one."""
    from housewire_model.config import load_config
    from housewire_model.train import train_autoencoder

    data = _boxes(tmp_path / "ds")
    sets = ["train_autoencoder.augment=false", "autoencoder.aux_weight=0", "train_autoencoder.warmup_steps=1"]
    out = tmp_path / "run"
    r = _torchrun(29517, ["autoencoder", "--data", str(data), "-o", str(out), "--steps", "3"],
                  [*sets, "train_autoencoder.batch_size=2"])
    ck = _assert_ranks_in_step(out / "autoencoder", ("model", "ema"))
    assert ck["step"] == 3 and ck["kind"] == "autoencoder"
    # rank 0 alone reports
    assert r.stdout.count("exact bins") == 1, r.stdout
    # the saved weights are plain (no DDP "module." prefix)
    assert not any(k.startswith("module.") for k in ck["model"])
    cfg = load_config("tiny", [*sets, "train_autoencoder.batch_size=4", "train_autoencoder.steps=3"])
    train_autoencoder(data, tmp_path / "one", cfg, device="cpu", progress=False)
    one = load_checkpoint(tmp_path / "one" / "autoencoder" / "last.pt")
    for part in ("model", "ema"):
        _assert_states_close(ck[part], one[part], 1e-4, part)


def test_torchrun_two_processes_train_polygen_as_one_on_the_global_batch(tmp_path):
    """PolyGen's two stages under torchrun: two processes of batch 1 end where one process of batch 2 on the
    same global batches ends (within 1e-5; measured 6e-7, where a rank training alone on its share is 4e-3
    away), both ranks exactly in step, and the segment checkpoint carries the vertex model the vertex stage
    ended with."""
    from housewire_model.config import load_config
    from housewire_model.train import train

    data = _boxes(tmp_path / "ds")
    sets = ["polygen.dim=32", "polygen.vertex_depth=1", "polygen.encoder_depth=1", "polygen.segment_depth=1",
            "polygen.heads=2", *[f"train_{s}.{k}" for s in ("vertex", "segment")
                                 for k in ("augment=false", "warmup_steps=1")]]
    out = tmp_path / "run"
    r = _torchrun(29518, ["--model", "polygen", "--data", str(data), "-o", str(out), "--steps", "3"],
                  [*sets, "train_vertex.batch_size=1", "train_segment.batch_size=1"])
    assert r.stdout.count("next: hwire sample") == 1, r.stdout  # rank 0 alone reports
    vertex = _assert_ranks_in_step(out / "vertex", ("model",))
    segment = _assert_ranks_in_step(out / "segment", ("model", "vertex"))
    assert vertex["step"] == segment["step"] == 3
    assert not any(k.startswith("module.") for k in segment["model"])
    _assert_states_close(segment["vertex"]["state"], vertex["model"], 0, "carried vertex model")
    cfg = load_config("tiny", [*sets, "train_vertex.batch_size=2", "train_segment.batch_size=2"], "polygen")
    train(data, tmp_path / "one", cfg, device="cpu", progress=False, steps=3)
    one_vertex = load_checkpoint(tmp_path / "one" / "vertex" / "last.pt")
    one_segment = load_checkpoint(tmp_path / "one" / "segment" / "last.pt")
    _assert_states_close(vertex["model"], one_vertex["model"], 1e-5, "vertex model")
    _assert_states_close(segment["model"], one_segment["model"], 1e-5, "segment model")
