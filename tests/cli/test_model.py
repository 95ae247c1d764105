"""``hwire train``, ``hwire sample`` and the bench on what they write, as a user runs them."""

from __future__ import annotations

import json
import os

from click.testing import CliRunner
from hwire.main import main

from tests.helpers import assert_samples_accounted_for


def _run(args, cwd=None):
    old = os.getcwd()
    if cwd:
        os.chdir(cwd)
    try:
        return CliRunner().invoke(main, [str(a) for a in args])
    finally:
        os.chdir(old)


def test_train_sample_validate_bench(tiny_dataset, tmp_path):
    # the brief's bare "hwire train": the tiny preset on ./dataset into runs/tiny
    (tmp_path / "dataset").symlink_to(tiny_dataset, target_is_directory=True)
    r = _run(["train", "--steps", "2", "-q"], cwd=tmp_path)
    assert r.exit_code == 0, r.output
    assert (tmp_path / "runs/tiny/autoencoder/last.pt").exists() and (tmp_path / "runs/tiny/transformer/last.pt").exists()
    assert "exact bins" in r.output and "codebook usage" in r.output
    metrics = json.loads((tmp_path / "runs/tiny/autoencoder/metrics.json").read_text())
    assert metrics["step"] == 2 and 0 <= metrics["exact_bins"] <= 1
    r = _run(["sample", "-n", "3", "--batch", "2", "--max-segments", "30", "--seed", "4", "-q"], cwd=tmp_path)
    assert r.exit_code == 0, r.output
    m = json.loads((tmp_path / "samples/manifest.json").read_text())
    assert m["format"] == "housewire-samples" and m["seed"] == 4 and m["config"]["name"] == "tiny"
    assert m["checkpoint"] == str((tmp_path / "runs/tiny/transformer/last.pt").resolve())
    assert assert_samples_accounted_for(tmp_path / "samples", 3) == m
    r = _run(["validate", tmp_path / "samples"])
    assert r.exit_code == 0, r.output
    r = _run(["info", tmp_path / "samples"])
    assert r.exit_code == 0 and f"samples {m['written']}" in r.output, r.output
    if m["written"]:
        r = _run(["render", tmp_path / "samples", "--grid", "2", "-o", tmp_path / "s.png"])
        assert r.exit_code == 0 and (tmp_path / "s.png").stat().st_size > 0, r.output
    if m["written"]:
        # the bench finds the training dataset through the manifest
        r = _run(["bench", tmp_path / "samples", "--metrics", "cvp,kld", "--split", "test"], cwd=tmp_path)
        assert r.exit_code == 0, r.output
        assert "against 4 reference houses" in r.output
    # the same seed gives the same bytes
    r = _run(["sample", "-n", "3", "--batch", "2", "--max-segments", "30", "--seed", "4", "-q", "-o", "again"], cwd=tmp_path)
    assert r.exit_code == 0, r.output
    for f in m["files"]:
        assert (tmp_path / "samples" / f).read_bytes() == (tmp_path / "again" / f).read_bytes()
    # sampling into a folder of houses is refused, then replaces them all with --overwrite
    r = _run(["sample", "-n", "1", "--max-segments", "30", "-q", "-o", "again"], cwd=tmp_path)
    assert r.exit_code == 1 and "--overwrite" in r.output and r.output.count("\n") == 1
    r = _run(["sample", "-n", "1", "--max-segments", "30", "-q", "-o", "again", "--overwrite", "--seed", "9"], cwd=tmp_path)
    assert r.exit_code == 0, r.output
    m2 = json.loads((tmp_path / "again/manifest.json").read_text())
    assert sorted(p.name for p in (tmp_path / "again").glob("*.npz")) == m2["files"] and len(m2["files"]) <= 1
    # --overwrite never deletes a folder hwire sample did not write
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "keep.npz").write_bytes(b"x")
    r = _run(["sample", "-n", "1", "-q", "-o", "mine", "--overwrite"], cwd=tmp_path)
    assert r.exit_code == 1 and (tmp_path / "mine" / "keep.npz").read_bytes() == b"x"


def test_train_stages_separately_and_resume(tiny_dataset, tmp_path):
    out = tmp_path / "run"
    r = _run(["train", "autoencoder", "--data", tiny_dataset, "-o", out, "--steps", "2", "-q"])
    assert r.exit_code == 0, r.output
    r = _run(["train", "transformer", "--data", tiny_dataset, "-o", out, "--steps", "2", "-q",
              "--autoencoder", out / "autoencoder/last.pt"])
    assert r.exit_code == 0, r.output
    # again without --resume: refused in one line, nothing overwritten
    before = (out / "transformer/last.pt").read_bytes()
    r = _run(["train", "transformer", "--data", tiny_dataset, "-o", out, "--steps", "2", "-q",
              "--autoencoder", out / "autoencoder/last.pt"])
    assert r.exit_code == 1 and r.output.count("\n") == 1 and "--resume" in r.output
    assert (out / "transformer/last.pt").read_bytes() == before
    r = _run(["train", "transformer", "--data", tiny_dataset, "-o", out, "--steps", "3", "-q", "--resume",
              "--autoencoder", out / "autoencoder/last.pt"])
    assert r.exit_code == 0, r.output
    assert "step 3" in r.output
    # a bare --resume: the run's checkpoint carries its autoencoder
    r = _run(["train", "transformer", "--data", tiny_dataset, "-o", out, "--steps", "4", "-q", "--resume"])
    assert r.exit_code == 0, r.output
    assert "step 4" in r.output
    # a new run needs one first stage, and only one
    for extra, needle in (([], "--autoencoder CKPT or --init CKPT"), (["--resume"], "--autoencoder CKPT or --init CKPT"),
                          (["--autoencoder", out / "autoencoder/last.pt", "--init", out / "transformer/last.pt"],
                           "not both")):
        r = _run(["train", "transformer", "--data", tiny_dataset, "-o", tmp_path / "new", "--steps", "1", "-q", *extra])
        assert r.exit_code == 1 and needle in r.output and r.output.count("\n") == 1, r.output
    assert not (tmp_path / "new" / "transformer").exists()


def test_errors_are_one_line(tiny_dataset, tmp_path):
    cases = [
        (["sample", "--checkpoint", tmp_path / "none.pt", "-o", tmp_path / "s"], "no such checkpoint"),
        (["train", "--data", tiny_dataset, "-o", tmp_path / "r", "--set", "autoencoder.bogus=1"], "unknown config key"),
        (["train", "--data", tmp_path / "nodata", "-o", tmp_path / "r2", "--steps", "1"], "nodata"),
        (["train", "--config", "huge", "-o", tmp_path / "r3"], "no preset of that name"),
    ]
    for args, needle in cases:
        r = _run(args)
        assert r.exit_code == 1, (args, r.output)
        assert needle in r.output and r.output.startswith("hwire: error:") and r.output.count("\n") == 1, r.output
    # an autoencoder checkpoint is not a sampler
    r = _run(["train", "autoencoder", "--data", tiny_dataset, "-o", tmp_path / "a", "--steps", "1", "-q"])
    assert r.exit_code == 0, r.output
    r = _run(["sample", "--checkpoint", tmp_path / "a/autoencoder/last.pt", "-o", tmp_path / "s"])
    assert r.exit_code == 1 and "expected a transformer checkpoint" in r.output


BASELINE_SETS = {
    "polygen": ["polygen.dim=32", "polygen.vertex_depth=1", "polygen.encoder_depth=1", "polygen.segment_depth=1",
                "polygen.heads=2", "polygen.max_vertices=32", "polygen.max_segments=32"],
    "meshgpt": ["autoencoder.dim=32", "autoencoder.sage_dims=[16,32]", "autoencoder.codebook_size=32",
                "autoencoder.resnet_blocks=1", "transformer.dim=32", "transformer.coarse_depth=1",
                "transformer.fine_depth=0", "transformer.heads=2", "transformer.max_segments=32"],
}


def test_baselines_train_sample_and_bench(tmp_path):
    from tests.helpers import three_small_houses

    three_small_houses(tmp_path / "dataset")
    for model, stages in (("polygen", ("vertex", "segment")), ("meshgpt", ("autoencoder", "transformer"))):
        sets = [a for s in BASELINE_SETS[model] for a in ("--set", s)]
        r = _run(["train", "--model", model, "--steps", "2", "-q", *sets], cwd=tmp_path)
        assert r.exit_code == 0, r.output
        run = tmp_path / "runs" / f"{model}-tiny"
        assert all((run / s / "last.pt").exists() for s in stages)
        assert r.output.count("next: ") == 1 and f"next: hwire sample --checkpoint runs/{model}-tiny/{stages[1]}/last.pt" in r.output
        r = _run(["sample", "--checkpoint", run, "-n", "2", "-q", "-o", f"s-{model}"], cwd=tmp_path)
        assert r.exit_code == 0, r.output
        m = json.loads((tmp_path / f"s-{model}" / "manifest.json").read_text())
        assert m["model"] == model and m["config"]["model"] == model
        assert m["checkpoint"] == str((run / stages[1] / "last.pt").resolve())
        if m["written"]:
            r = _run(["bench", tmp_path / f"s-{model}", "--metrics", "cvp,kld", "--split", "train"], cwd=tmp_path)
            assert r.exit_code == 0 and "against 3 reference houses" in r.output, r.output
        if model == "polygen":  # packed to share, it samples like the run
            r = _run(["pack", run / "segment/last.pt", "-o", "p.pt"], cwd=tmp_path)
            assert r.exit_code == 0 and "step 2" in r.output, r.output
            r = _run(["sample", "--checkpoint", "p.pt", "-n", "2", "-q", "-o", "s-packed"], cwd=tmp_path)
            assert r.exit_code == 0, r.output
            assert json.loads((tmp_path / "s-packed/manifest.json").read_text())["model"] == "polygen"
    cases = [
        (["train", "autoencoder", "--model", "polygen", "-o", "x"], "not a stage of polygen"),
        (["train", "--model", "polygen", "--config", "small", "-o", "x"], "presets of polygen: paper, tiny"),
        (["sample", "--checkpoint", "runs/polygen-tiny", "--top-k", "3", "-o", "y"], "--top-p"),
        (["sample", "--checkpoint", "runs/meshgpt-tiny", "--top-p", "0.5", "-o", "y"], "--top-k"),
        (["sample", "--checkpoint", "runs/polygen-tiny/vertex/last.pt", "-o", "y"], "expected a segment checkpoint"),
        (["sample", "--checkpoint", "dataset", "-o", "y"], "not a trained run directory"),
    ]
    for args, needle in cases:
        r = _run(args, cwd=tmp_path)
        assert r.exit_code == 1 and needle in r.output and r.output.count("\n") == 1, (args, r.output)
    assert not (tmp_path / "y").exists()  # the refusals wrote nothing
