"""Models per second of ``build-dataset --from abc``, per core, and the YAML loaders compared.

    .venv/bin/python benchmarks/abc_build.py [--n 200] [--big 40] [--repeat 3]

Target: at least 20 models a second a core. Synthetic planar models
(``housewire_data.abc.synth``: random prisms, their edges subdivided, their
faces filled with mesh vertices) are written in ABC's layout at two sizes:
``small`` (a few dozen mesh vertices) and ``ABC-sized`` (about 20,000 mesh
vertices and 30,000 triangles a model, the low end of real ABC meshes, whose
feature files list every index). Each is built in one process (``--workers
1``: the rate is per core) with each feature-file reader: ``fast`` (the
default, :mod:`housewire_data.abc.fastyaml`), ``c`` (libyaml's C loader) and
``python`` (PyYAML's pure-Python loader, on fewer models). The machine is
shared, so each build runs ``--repeat`` times and the best run counts, and
the rate is also given in the process's CPU time (what one core does when it
is not shared); the ratios between readers, measured in the same run, are
what carries over.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from housewire_data.abc import AbcParams, build_abc_dataset
from housewire_data.abc.synth import polyhedron_model, random_prism, write_model
from housewire_data.build.pool import DatasetOptions

TARGET = 20.0  # models per second per core


def _write(root: Path, n: int, subdivide: int, interior: int, seed: int) -> tuple[int, int]:
    rng = np.random.default_rng(seed)
    nbytes = 0
    verts = 0
    for i in range(n):
        mv, tris, feats = polyhedron_model(*random_prism(rng), subdivide=subdivide, interior=interior, seed=rng)
        obj, feat = write_model(root, i, mv, tris, feats)
        nbytes += obj.stat().st_size + feat.stat().st_size
        verts += len(mv)
    return nbytes // n, verts // n


def _rate(root: Path, n: int, out: Path, loader: str, repeat: int, workers: int = 1
          ) -> tuple[float, list[float], float]:
    """Best wall-clock rate, every run's, and the best rate in this process's CPU time (one worker)."""
    runs, cpu = [], []
    for r in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        m = build_abc_dataset(root, out / f"{loader}-{workers}-{r}", AbcParams(), DatasetOptions(),
                              workers=workers, progress=False, loader=loader)
        runs.append(n / (time.perf_counter() - t))
        cpu.append(n / (time.process_time() - c))
        assert not m.dropped and sum(m.counts.values()) == n, m.dropped[:3]
    return max(runs), runs, max(cpu)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200, help="small models")
    ap.add_argument("--big", type=int, default=40, help="ABC-sized models")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        sizes = {"small": (args.n, 2, 0), "ABC-sized": (args.big, 40, 1500)}
        for label, (n, subdivide, interior) in sizes.items():
            root = tmp / label
            size, verts = _write(root, n, subdivide, interior, seed=0)
            print(f"{label}: {n} models, {verts:,} mesh vertices and {size / 1e6:.2f} MB of obj + yml a model")
            rates = {}
            for loader in ("fast", "c", "python"):
                m = n if loader != "python" else max(4, n // 10)
                sub = root if m == n else _subset(root, tmp / f"{label}-sub", m)
                best, runs, cpu = _rate(sub, m, tmp / "out", loader, args.repeat if loader != "python" else 1)
                rates[loader] = best
                print(f"  {loader:>6}: {best:7.1f} models/s on one core ({best / TARGET:.2f}x the target of "
                      f"{TARGET:.0f}; runs: {', '.join(f'{x:.1f}' for x in runs)}); in CPU time {cpu:.1f} "
                      f"models/s ({cpu / TARGET:.2f}x)")
            print(f"  fast / c: {rates['fast'] / rates['c']:.1f}x; c / python: {rates['c'] / rates['python']:.1f}x")
        best, runs, _ = _rate(tmp / "small", args.n, tmp / "out", "fast", args.repeat, workers=2)
        print(f"small, 2 workers: {best:.1f} models/s (runs: {', '.join(f'{x:.1f}' for x in runs)})")


def _subset(root: Path, dst: Path, m: int) -> Path:
    """The first ``m`` models of a chunk, linked into ``dst``."""
    for sub in ("obj", "feat"):
        (dst / sub).mkdir(parents=True, exist_ok=True)
        for d in sorted((root / sub).iterdir())[:m]:
            (dst / sub / d.name).symlink_to(d)
    return dst


if __name__ == "__main__":
    main()
