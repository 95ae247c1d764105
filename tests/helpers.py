"""Builders shared by the tests: hand-made houses and plans, and the tiny
model's memorizing config. (Shared here, not imported from other test files.)"""

from __future__ import annotations

import csv
import os
import shutil
from pathlib import Path
from typing import Callable

import numpy as np
from scipy import ndimage

from housewire_data.format.house import House
from housewire_data.plans.codes import EXTERIOR_WALL, EXTERNAL_AREA, INTERIOR_WALL
from housewire_data.plans.rplan import Plan

__all__ = ["box_house", "ridge_house", "three_small_houses", "make_plan", "overfit_config", "log_rows",
           "assert_steps_follow_the_teacher", "assert_samples_accounted_for", "assert_cache_samples_the_same",
           "made_once"]


def box_house(source=7, offset=0.0):
    """A unit cube prism (exterior) plus a one-segment 'roof'."""
    v = np.array(
        [[-0.5, -0.5, -0.1], [0.5, -0.5, -0.1], [0.5, 0.5, -0.1], [-0.5, 0.5, -0.1],
         [-0.5, -0.5, 0.1], [0.5, -0.5, 0.1], [0.5, 0.5, 0.1], [-0.5, 0.5, 0.1],
         [0.0, -0.3, 0.4], [0.0, 0.3, 0.4]]
    ) + offset
    l = [[0, 1], [1, 2], [2, 3], [0, 3], [4, 5], [5, 6], [6, 7], [4, 7], [0, 4], [1, 5], [2, 6], [3, 7], [8, 9]]
    return House.make(v, l, [0] * 12 + [2], [0] * 12 + [1], [-1, -1], source)


def ridge_house(source=9, offset=0.0):
    """The box prism with a two-segment ridge roof."""
    b = box_house()
    v = np.vstack([b.vertices[:8], [[-0.3, 0.0, 0.35], [0.0, 0.0, 0.45], [0.3, 0.0, 0.35]]]) + offset
    lines = np.vstack([b.lines[:12], [[8, 9], [9, 10]]])
    return House.make(v, lines, [0] * 12 + [2, 2], [0] * 12 + [1, 1], [-1, -1], source)


def three_small_houses(path):
    """A dataset at ``path`` whose train split is two boxes and a ridge house (the baselines memorize it)."""
    from housewire_data.format.dataset import write_dataset
    from housewire_data.format.house import HouseSet

    hs = [box_house(1, 0.0), box_house(2, 0.1), ridge_house(3, -0.1)]
    write_dataset(path, {"train": HouseSet.from_houses(hs, "semantic")})
    return path


def make_plan(inside_rects, rooms, plan_id=0):
    """``inside_rects``: (r0, r1, c0, c1) inclusive pixel ranges whose union is the
    inside; ``rooms``: (r0, r1, c0, c1, category) or (mask, category)."""
    inside = np.zeros((256, 256), bool)
    for r0, r1, c0, c1 in inside_rects:
        inside[r0 : r1 + 1, c0 : c1 + 1] = True
    ring = ndimage.binary_dilation(inside, np.ones((3, 3), bool), iterations=3) & ~inside
    boundary = np.where(ring, 127, 0).astype(np.uint8)
    category = np.full((256, 256), EXTERNAL_AREA, np.uint8)
    category[inside] = INTERIOR_WALL
    category[ring] = EXTERIOR_WALL
    instance = np.zeros((256, 256), np.uint8)
    for k, room in enumerate(rooms, 1):
        if len(room) == 2:
            mask, cat = room
        else:
            r0, r1, c0, c1, cat = room
            mask = np.zeros_like(inside)
            mask[r0 : r1 + 1, c0 : c1 + 1] = True
        instance[mask] = k
        category[mask] = cat
    return Plan(boundary, category, instance, np.where(inside, 255, 0).astype(np.uint8), plan_id)


def overfit_config(ae_steps: int = 250, tf_steps: int = 200):
    """The tiny preset with the rates and steps that memorize 16 houses."""
    from housewire_model.config import load_config

    return load_config("tiny", {
        "train_autoencoder.steps": ae_steps, "train_autoencoder.lr": 3e-3, "train_autoencoder.augment": False,
        "train_autoencoder.log_every": 10, "train_autoencoder.checkpoint_every": 10_000,
        "train_transformer.steps": tf_steps, "train_transformer.lr": 2e-3, "train_transformer.augment": False,
        "train_transformer.log_every": 10, "train_transformer.checkpoint_every": 10_000,
    })


def made_once(tmp_path_factory, name: str, make: Callable[[Path], object]) -> Path:
    """The folder ``name`` that ``make(folder)`` fills, made once per test run. Under pytest-xdist the workers
    share it: the first to ask makes it in their common temporary folder while holding a file lock, the
    others wait on the lock and then read what it made (pytest-xdist's "making session-scoped fixtures
    execute only once"). Without xdist it is a folder of the session's own."""
    from filelock import FileLock

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the run's folder, above each worker's own
    out, done = root / name, root / f"{name}.done"
    with FileLock(f"{out}.lock"):
        if not done.exists():
            shutil.rmtree(out, ignore_errors=True)  # what a worker that failed left
            make(out)
            done.touch()
    return out


def log_rows(path):
    """A training ``log.csv`` as ``{step: row}``."""
    with open(path, newline="") as f:
        return {int(r["step"]): r for r in csv.DictReader(f)}


def assert_steps_follow_the_teacher(model, state, teacher, flat, cache: bool, tokens_per_segment: int,
                                    coords=None) -> None:
    """Step a transformer through ``flat`` (B, P) tokens from ``state`` and assert that every step's
    logits equal the training forward's ``teacher`` (B, P + 1, V), the end token masked inside a
    segment as sampling masks it: the same entries finite, and those equal within 1e-4. ``coords``
    (B, S, K), for a model that reads coordinates: each segment's, pushed with its last token."""
    import torch

    for p in range(teacher.shape[1]):
        step = model.next_logits(state, cache=cache)
        t = teacher[:, p].clone()
        if p % tokens_per_segment:
            t[:, model.end] = float("-inf")
        finite = torch.isfinite(t)
        assert torch.equal(finite, torch.isfinite(step))
        assert torch.allclose(step[finite], t[finite], atol=1e-4), p
        if p < flat.shape[1]:
            if coords is None:
                model.push(state, flat[:, p], cache=cache)
            else:
                last = p % tokens_per_segment == tokens_per_segment - 1
                model.push(state, flat[:, p], cache=cache, coords=coords[:, p // tokens_per_segment] if last else None)


def assert_samples_accounted_for(out, n: int) -> dict:
    """A samples folder of ``n`` requested houses: each index written (as ``{index:05d}.npz``, in order, the
    files on disk exactly those) or listed invalid with a reason, never both; the v1 copy holds the written
    houses, equal to their files. Returns the manifest."""
    import json
    from pathlib import Path

    from housewire_data.format.dataset import read_dataset
    from housewire_data.format.published import read_official_file

    out = Path(out)
    m = json.loads((out / "manifest.json").read_text())
    written = [int(f[:5]) for f in m["files"]]
    bad = [d["index"] for d in m["invalid"]]
    assert sorted(written + bad) == list(range(n)), (written, bad)
    assert m["files"] == [f"{i:05d}.npz" for i in sorted(written)] and m["written"] == len(written)
    assert sorted(p.name for p in out.glob("*.npz")) == m["files"]
    assert all(isinstance(d["reason"], str) and d["reason"] for d in m["invalid"])
    v1 = list(read_dataset(out / "v1"))
    assert len(v1) == len(written)
    for h, f in zip(v1, m["files"]):
        v, lines = read_official_file(out / f)
        assert np.array_equal(h.vertices, v) and np.array_equal(h.lines, lines), f
    return m


def assert_cache_samples_the_same(run, out: Path, n: int = 2, seed: int = 3, max_segments: int = 20):
    """``n`` houses sampled from ``run`` with the key/value cache into ``out / "a"`` and without it into
    ``out / "b"``: every sequence is accounted for (:func:`assert_samples_accounted_for`), and the two folders
    hold the same files, byte for byte. Returns the cached run's report."""
    from housewire_model.generate import sample_houses

    a = sample_houses(run, n, out / "a", seed=seed, max_segments=max_segments, progress=False)
    sample_houses(run, n, out / "b", seed=seed, max_segments=max_segments, cache=False, progress=False)
    assert a.written + len(a.invalid) == n
    assert_samples_accounted_for(out / "a", n)
    assert sorted(p.name for p in (out / "a").glob("*.npz")) == sorted(p.name for p in (out / "b").glob("*.npz"))
    for p in (out / "a").glob("*.npz"):
        assert (out / "b" / p.name).read_bytes() == p.read_bytes()
    return a
