"""The reference model's learning curve: what its samples are worth along a run.

    .venv/bin/python benchmarks/learning_curve.py --run RUN [--reference DS] [--split test]
        [-n 64] [--points 2048] [--temperature 1.0] [--seed 0] [--max-segments S] [--loss-n 128] [--out RUN/curve]
        [--snapshots-only]
        [--train --data DS --config small [--set KEY=VALUE ...] [--steps N]]

With ``--train`` it first runs ``hwire train --data DS -o RUN --config ...
--resume`` (so a killed run continues where it stopped); the config's
``snapshot_every`` decides where the curve has points (``small`` keeps a
transformer snapshot every 1,000 steps). Then, for every transformer snapshot
(``RUN/transformer/snapshots/step-*.pt``) and the last checkpoint, it samples
``-n`` houses as ``hwire sample`` does and benches them as ``hwire bench
--metrics cd,cvp,kld`` does (both in this process) against the reference split (default: the dataset the
run was trained on, its test split), and measures the transformer's
teacher-forced loss on the first ``--loss-n`` houses of that split
(:func:`housewire_model.heldout.heldout_loss`): where it turns up while the
training loss still falls, the run is memorizing its houses. Each point is
kept in ``OUT/curve.json``, so a rerun evaluates only new snapshots. A run
started from another run's checkpoint (``hwire train transformer --init``)
continues that run's curve: the checkpoint is its first point, and its steps
and minutes count on from it.

It prints one row per point and plots, against training time (both stages,
the autoencoder first), COV-CD, MMD-CD, 1-NN-CD, 2L/3L-CVP, the component
KLD, the share of sampled sequences that decode to valid houses, the held-out
and training losses, and from the training logs the autoencoder's exact bins
and the transformer's token accuracy (``OUT/learning_curve.png``).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

HWIRE = [sys.executable, "-m", "hwire"]
KEYS = ("COV-CD", "MMD-CD", "1-NN-CD", "2L-CVP", "3L-CVP", "KLD", "heldout_loss")


def _hwire(*args) -> None:
    """Run one hwire command; its output goes to our stderr, a failure stops us."""
    r = subprocess.run([*HWIRE, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode:
        sys.exit(f"hwire {' '.join(map(str, args))} failed:\n{r.stdout}")
    print(r.stdout.rstrip(), file=sys.stderr)


def _log(path: Path) -> list[dict[str, float]]:
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items() if v not in ("", None)} for row in csv.DictReader(f)]


def _run_of(path: Path) -> Path:
    """The run directory of a transformer checkpoint (RUN/transformer/last.pt or RUN/transformer/snapshots/*.pt)."""
    return path.parents[2] if path.parent.name == "snapshots" else path.parents[1]


def _checkpoint_info(path: Path, seen: frozenset = frozenset()) -> dict:
    """Step and training seconds of a transformer checkpoint, counted from the start of its first run: a run
    started from another run's checkpoint (``hwire train transformer --init``) continues that run's count."""
    import torch

    ck = torch.load(path, map_location="cpu", weights_only=True)
    info = {"step": int(ck["step"]), "elapsed": float(ck.get("elapsed", float("nan"))),
            "dataset": ck.get("dataset"), "root": _run_of(path)}
    origin = _origin(path, ck)
    if origin is not None and origin.resolve() in seen | {path.resolve()}:
        sys.exit(f"{path}: started from {origin}, which started from it (a cycle of --init)")
    if origin is not None:
        first = _checkpoint_info(origin, seen | {path.resolve()})
        info.update(step=info["step"] + first["step"], elapsed=info["elapsed"] + first["elapsed"],
                    root=first["root"])
    return info


def _origin(path: Path, ck: dict | None = None) -> Path | None:
    """The checkpoint a transformer run was started from (``--init``), if it was and it is still there."""
    import torch

    ck = torch.load(path, map_location="cpu", weights_only=True) if ck is None else ck
    src = (ck.get("autoencoder") or {}).get("from")
    return Path(src) if src and Path(src).exists() else None


def _run_checkpoints(run: Path) -> tuple[list[Path], Path | None]:
    """A run's transformer snapshots, by step, and its last checkpoint (None when there is none yet)."""
    final = run / "transformer" / "last.pt"
    return sorted((run / "transformer" / "snapshots").glob("step-*.pt")), final if final.exists() else None


def _run_origin(run: Path) -> Path | None:
    """The checkpoint a run's transformer was started from (``--init``), as its checkpoints record it."""
    snaps, final = _run_checkpoints(run)
    probe = snaps + ([final] if final else [])
    return _origin(probe[0]) if probe else None


def _autoencoder_seconds(run: Path) -> float:
    """The training seconds of a run's autoencoder (0 for a run without one)."""
    ae = _log(run / "autoencoder" / "log.csv")
    return ae[-1]["seconds"] if ae else 0.0


def _points(run: Path, last: bool = True) -> list[Path]:
    """The transformer checkpoints to evaluate, by step: the one the run started from (if any), its snapshots and
    (with ``last``) its last checkpoint."""
    snaps, final = _run_checkpoints(run)
    origin = _run_origin(run)
    return ([origin] if origin is not None else []) + snaps + ([final] if last and final else [])


def evaluate_point(ckpt: Path, work: Path, reference: Path, split: str, n: int, points: int, temperature: float,
                   seed: int, max_segments: int | None = None, loss_n: int = 128, name: str | None = None) -> dict:
    """Sample ``n`` houses from one checkpoint and bench them; the metrics, the valid share and the
    teacher-forced loss on the first ``loss_n`` houses of the reference split (``heldout_loss``)."""
    from housewire_model.generate import sample_houses
    from housewire_model.heldout import heldout_loss

    name = name or ckpt.stem
    samples = work / f"samples-{name}"
    report = work / f"bench-{name}.json"
    # what `hwire sample --checkpoint CKPT -n N -o SAMPLES --temperature T --seed S --overwrite` writes, in this
    # process (a point costs its sampling, not a fresh interpreter's imports of torch and the model's libraries)
    r = sample_houses(ckpt, n, samples, temperature=temperature, seed=seed, max_segments=max_segments,
                      progress=False, overwrite=True)
    print(f"wrote {r.written} houses to {samples} in {r.seconds:.1f} s", file=sys.stderr)
    manifest = json.loads((samples / "manifest.json").read_text())
    row = {"valid": 100.0 * manifest["written"] / manifest["requested"]}
    if loss_n:
        import torch

        held = heldout_loss(ckpt, reference, split, n=loss_n, device="cuda" if torch.cuda.is_available() else "cpu")
        row.update({"heldout_loss": held.loss, "heldout_accuracy": 100.0 * held.accuracy})
    if manifest["written"]:
        # what `hwire bench SAMPLES --reference REF --split SPLIT --points P --metrics cd,cvp,kld --json REPORT`
        # does, in this process too (its table goes to stderr, as the training's output does)
        import contextlib

        from housewire_bench.config import resolve_config
        from housewire_bench.run import run_bench

        bench = run_bench(samples, reference, split,
                          resolve_config(points=points, metrics=("cd", "cvp", "kld"), progress=False))
        with contextlib.redirect_stdout(sys.stderr):
            bench.print()
        bench.write_json(report)
        row.update(json.loads(report.read_text())["metrics"])
    return row


def learning_curve(run: Path, reference: Path | None, split: str, n: int, points: int, temperature: float,
                   seed: int, out: Path, max_segments: int | None = None, loss_n: int = 128,
                   last: bool = True) -> list[dict]:
    """Evaluate every transformer checkpoint of ``run`` not yet in ``out/curve.json``; return all points.

    A run started from another run's checkpoint (``--init``) has that checkpoint as its first point, and its
    steps and minutes go on from it (the minutes from the first run's autoencoder on)."""
    out.mkdir(parents=True, exist_ok=True)
    store = out / "curve.json"
    done = json.loads(store.read_text()) if store.exists() else {}
    for ckpt in _points(run, last):
        info = _checkpoint_info(ckpt)
        key = f"{info['step']}"
        if key in done:
            continue
        ref = reference or Path(info["dataset"])
        ae_seconds = _autoencoder_seconds(info["root"])
        row = evaluate_point(ckpt, out, ref, split, n, points, temperature, seed, max_segments, loss_n,
                             name=f"step-{info['step']:06d}")
        done[key] = {"step": info["step"], "minutes": (ae_seconds + info["elapsed"]) / 60, **row}
        tmp = store.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(done, indent=2) + "\n")
        os.replace(tmp, store)
    return sorted(done.values(), key=lambda r: r["step"])


def _training_logs(run: Path) -> tuple[list[dict], list[dict]]:
    """The autoencoder's and the transformer's training log rows, ``minutes`` from the start of the first run (a
    run started from another's checkpoint follows that run's rows up to the checkpoint)."""
    origin = _run_origin(run)
    if origin is None:
        ae = _log(run / "autoencoder" / "log.csv")
        ae_end = _autoencoder_seconds(run)
        tf = [{**r, "minutes": (ae_end + r["seconds"]) / 60} for r in _log(run / "transformer" / "log.csv")]
        return [{**r, "minutes": r["seconds"] / 60} for r in ae], tf
    first = _checkpoint_info(origin)
    ae, tf = _training_logs(_run_of(origin))
    tf = [r for r in tf if r["step"] < first["step"]]
    start = first["elapsed"] + _autoencoder_seconds(first["root"])
    return ae, tf + [{**r, "step": r["step"] + first["step"], "minutes": (start + r["seconds"]) / 60}
                     for r in _log(run / "transformer" / "log.csv")]


def plot(run: Path, rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ae, tf = _training_logs(run)
    x = [r["minutes"] for r in rows]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    ax = axes[0, 0]
    if ae:
        ax.plot([r["minutes"] for r in ae], [100 * r["exact_bins"] for r in ae], label="autoencoder exact bins")
    if tf:
        ax.plot([r["minutes"] for r in tf], [100 * r["accuracy"] for r in tf], label="transformer token accuracy")
    ax.set_title("training batches (%)")
    panels = [
        (axes[0, 1], ("COV-CD", "1-NN-CD"), "COV-CD, 1-NN-CD (%)", (40, 75)),
        (axes[0, 2], ("MMD-CD",), "MMD-CD (x 10^3)", None),
        (axes[1, 0], ("2L-CVP", "3L-CVP", "valid"), "2L/3L-CVP, valid sequences (%)", (95, 90, 90)),
        (axes[1, 1], ("KLD",), "component-count KLD", (1.0,)),
    ]
    for ax, keys, title, targets in panels:
        for k in keys:
            ax.plot(x, [r.get(k, float("nan")) for r in rows], "o-", label=k)
        for t in targets or ():
            ax.axhline(t, color="grey", lw=0.6, ls="--")
        ax.set_title(title)
    ax = axes[1, 2]
    if tf:
        ax.plot([r["minutes"] for r in tf], [r["loss"] for r in tf], lw=0.5, alpha=0.6, label="training batches")
    ax.plot(x, [r.get("heldout_loss", float("nan")) for r in rows], "o-", label="held-out houses")
    ax.set_title("transformer loss (nats a token)")
    for ax in axes.flat:
        ax.set_xlabel("training minutes (autoencoder, then transformer)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{Path(run).name}: last point at step {rows[-1]['step'] if rows else '-'}", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", type=Path, required=True, help="Run directory (RUN/autoencoder, RUN/transformer).")
    p.add_argument("--reference", type=Path, default=None, help="Dataset to bench against (default: the run's).")
    p.add_argument("--split", default="test")
    p.add_argument("-n", type=int, default=64, help="Houses sampled at each point.")
    p.add_argument("--points", type=int, default=2048, help="Points per house for CD.")
    p.add_argument("--temperature", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-segments", type=int, default=None, help="Stop sampled houses here (default: the model's).")
    p.add_argument("--loss-n", type=int, default=128,
                   help="Reference houses the held-out loss is measured on at each point (0: none).")
    p.add_argument("--out", type=Path, default=None, help="Default: RUN/curve.")
    p.add_argument("--snapshots-only", action="store_true",
                   help="Leave out RUN/transformer/last.pt (a run still training: its last checkpoint moves).")
    p.add_argument("--train", action="store_true", help="Train (or resume) the run first.")
    p.add_argument("--data", type=Path, default=Path("dataset"))
    p.add_argument("--config", default="small")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--steps", type=int, default=None)
    a = p.parse_args(argv)
    if a.train:
        args = ["train", "--data", a.data, "-o", a.run, "--config", a.config, "--resume", "-q"]
        for o in a.overrides:
            args += ["--set", o]
        if a.steps:
            args += ["--steps", a.steps]
        _hwire(*args)
    out = a.out or a.run / "curve"
    rows = learning_curve(a.run, a.reference, a.split, a.n, a.points, a.temperature, a.seed, out, a.max_segments,
                          a.loss_n, last=not a.snapshots_only)
    print(f"{'step':>7} {'minutes':>8} {'valid':>6} " + " ".join(f"{k.replace('heldout_loss', 'held-out'):>8}"
                                                                 for k in KEYS))
    for r in rows:
        print(f"{r['step']:>7} {r['minutes']:>8.1f} {r['valid']:>6.1f} "
              + " ".join(f"{r[k]:>8.{3 if k == 'heldout_loss' else 2}f}" if k in r else f"{'-':>8}" for k in KEYS))
    plot(a.run, rows, out / "learning_curve.png")
    print(f"wrote {out / 'curve.json'} and {out / 'learning_curve.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
