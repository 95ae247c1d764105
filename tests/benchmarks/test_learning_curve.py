"""benchmarks/learning_curve.py end to end on a tiny setting, so it cannot rot."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "learning_curve.py"


def test_learning_curve_trains_samples_benches_and_plots(tiny_dataset, tmp_path):
    run = tmp_path / "run"
    args = [sys.executable, str(SCRIPT), "--train", "--data", str(tiny_dataset), "--run", str(run), "--config", "tiny",
            "--set", "train_autoencoder.steps=2", "--set", "train_transformer.steps=3",
            "--set", "train_transformer.snapshot_every=2", "-n", "2", "--points", "64", "--max-segments", "24"]
    r = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    # a snapshot at step 2 (no optimizer inside) and the last checkpoint at step 3: two points
    assert [p.name for p in (run / "transformer" / "snapshots").iterdir()] == ["step-000002.pt"]
    curve = json.loads((run / "curve" / "curve.json").read_text())
    assert sorted(curve) == ["2", "3"]
    for key, row in curve.items():
        assert row["step"] == int(key) and row["minutes"] > 0 and 0 <= row["valid"] <= 100
        if row["valid"]:
            assert 0 <= row["2L-CVP"] <= 100 and 0 <= row["COV-CD"] <= 100 and row["KLD"] >= 0
        assert row["heldout_loss"] > 0 and 0 <= row["heldout_accuracy"] <= 100
    assert curve["3"]["minutes"] > curve["2"]["minutes"]
    png = run / "curve" / "learning_curve.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "step" in r.stdout and "wrote" in r.stdout
    # a rerun evaluates nothing new and prints the same rows
    again = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and again.stdout == r.stdout


def test_a_run_started_from_a_checkpoint_continues_its_curve(tiny_dataset, tmp_path):
    run, more = tmp_path / "run", tmp_path / "more"
    base = [sys.executable, str(SCRIPT), "-n", "2", "--points", "64", "--max-segments", "24", "--loss-n", "4"]
    first = subprocess.run([*base, "--train", "--data", str(tiny_dataset), "--run", str(run), "--config", "tiny",
                            "--set", "train_autoencoder.steps=2", "--set", "train_transformer.steps=3",
                            "--set", "train_transformer.snapshot_every=2"], capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stdout + first.stderr
    start = run / "transformer" / "snapshots" / "step-000002.pt"
    r = subprocess.run([sys.executable, "-m", "hwire", "train", "transformer", "--data", str(tiny_dataset),
                        "--init", str(start), "-o", str(more), "--steps", "3", "-q"], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run([*base, "--run", str(more)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    curve = json.loads((more / "curve" / "curve.json").read_text())
    # the starting checkpoint (step 2), then the new run's snapshot at its step 2 and its last at 3, counted on
    assert sorted(curve, key=int) == ["2", "4", "5"]
    before = json.loads((run / "curve" / "curve.json").read_text())
    assert curve["2"]["minutes"] == before["2"]["minutes"]
    assert curve["2"]["minutes"] < curve["4"]["minutes"] < curve["5"]["minutes"]
    assert (more / "curve" / "learning_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
