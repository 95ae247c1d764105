"""What the paper's protocol would cost: the bench's rates measured here, grown to 8192 vs 7,900 houses.

    .venv/bin/python benchmarks/scale.py [--quick] [--n 125,250,500,1000] [--points 1024,4096]
                                         [--sample 8] [--workers 1]

For every distance the bench offers (CD; EMD as exact W1 and W2^2; PVD's
approxmatch) and each point count it measures, on synthetic houses:

- the share of the ``n (n - 1) / 2`` pairs of the union (``n = 2 N``, N houses a
  side) that each bound leaves in the race: a pruned run of the bench
  (``workers=1``; its CPU time is the core time) counts the pairs that reach
  each refinement (the dual certificates of 8 and 20 cells) and the exact
  distance; the share is fitted as ``a N^b`` over the N measured (least
  squares in log-log);
- the cost of each bound and of an exact pair, timed on a seeded sample of
  ``--sample`` pairs: the cheap bound's rows (per pair of a row), each
  refinement on random pairs, the exact value on pairs the pruned run
  computed exactly (read back from its ``--cache`` file), warm-started from
  the finest certificate as in the bench, and the exact value from scratch
  (what a brute force pays) on random pairs; approxmatch per pair in batches.
  These costs are taken as independent of N (the sampled pairs are timed at
  the largest N).

Then it prints the predicted core-hours of the paper's protocol (8192
samples vs 7,900 references, 4096 points: a union of 16,092 shapes), pruned
and brute force (every pair exact), and wall hours on 16, 64 and 256 cores
assuming perfect scaling. A prediction from rates measured on one
machine, not a measurement at that scale. ``--quick`` measures N = 40 and 80 at
1024 points only, takes the shares at 4096 points from those at 1024 and
times 3 pairs per setting: a few minutes.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from housewire_bench.approxmatch import approxmatch
from housewire_bench.cache import cloud_hash
from housewire_bench.clouds import point_clouds
from housewire_bench.distances import CD, EMD, EMD_W2SQ
from housewire_bench.evaluate import BenchConfig, evaluate
from housewire_bench.inputs import load_wireframes
from housewire_bench.workers import PairState
from housewire_data.build.house import BuildParams
from housewire_data.build.pool import DatasetOptions, build_dataset
from housewire_data.plans.synth import synth_plans

__all__ = ["main"]

PAPER_SAMPLES, PAPER_REFERENCES, PAPER_POINTS = 8192, 7900, 4096
CORES = (16, 64, 256)
VARIANTS = {"cd": ("cd", "w1", CD), "emd-w1": ("emd", "w1", EMD), "emd-w2sq": ("emd", "w2sq", EMD_W2SQ)}


def houses(n: int, tmp: Path, seed: int) -> list:
    synth_plans(n, tmp / "plans", seed=seed, progress=False)
    build_dataset(tmp / "plans", tmp / "ds", BuildParams(seed=seed), DatasetOptions(), workers=2, progress=False)
    return load_wireframes(tmp / "ds", split="all").houses


def timed(f, *args) -> float:
    """CPU seconds of ``f(*args)`` in this process (one thread: ``OMP_NUM_THREADS=1``, one
    worker): core time, which a loaded machine stretches far less than wall time."""
    t = time.process_time()
    f(*args)
    return time.process_time() - t


def shares(hs: list, n: int, points: int, variant: str, tmp: Path) -> dict:
    """A pruned run of ``n`` vs ``n`` houses: the share of pairs reaching each level, its core
    seconds, and the pairs it computed exactly (from its cache file)."""
    metric, emd, record = VARIANTS[variant]
    cache = tmp / f"cache-{variant}-{n}-{points}"
    cfg = BenchConfig(points=points, metrics=(metric,), emd_variant=emd, workers=1, progress=False, cache=str(cache))
    t = time.process_time()
    _, info = evaluate(hs[n : 2 * n], hs[:n], cfg)
    seconds = time.process_time() - t
    i = info[metric]
    total = i["pairs_total"]
    out = {name: v / total for name, v in i.get("pairs_bounded", {}).items()}
    out["exact"] = i["pairs_computed"] / total
    exact_pairs = [line.split()[:2] for line in (cache / f"{record.name}.pairs").read_text().splitlines()]
    return {"shares": out, "seconds": seconds, "total": total, "exact_pairs": exact_pairs}


def exact_indices(clouds: list, exact_pairs: list) -> list[tuple[int, int]]:
    """The pairs a pruned run computed exactly (by cloud hash, from its cache) as indices into ``clouds``,
    the clouds of the same houses in the run's order at the run's point count."""
    index = {cloud_hash(c): k for k, c in enumerate(clouds)}
    return [(index[a], index[b]) for a, b in exact_pairs if a in index and b in index]


def unit_costs(clouds: list, variant: str, known: list, sample: int, rng: np.random.Generator) -> dict:
    """Seconds per pair: the cheap bound (per row entry), each refinement, the exact value warm
    (on ``sample`` of the ``known`` pairs, those a pruned run computed exactly: indices into
    ``clouds``; random pairs if none) and from scratch; and the per-shape set-up of the bounds."""
    _, _, record = VARIANTS[variant]
    n = len(clouds)
    state = PairState(record, clouds)
    record.warm_up()
    costs: dict = {}
    t = time.process_time()
    refinements = record.refinements(clouds)
    bound = record.lower_bound(clouds, state.tree)
    costs["setup_per_shape"] = (time.process_time() - t) / n
    rows = rng.choice(n, size=min(sample, n), replace=False)
    costs["bound0"] = sum(timed(bound.row, int(u)) for u in rows) / (len(rows) * n)
    state = PairState(record, clouds, list(refinements.values()))
    pairs = [tuple(int(v) for v in rng.choice(n, size=2, replace=False)) for _ in range(sample)]
    for name, ref in refinements.items():
        costs[name] = sum(timed(ref.pair, i, j) for i, j in pairs) / len(pairs)
    picks = [known[k] for k in rng.choice(len(known), size=min(sample, len(known)), replace=False)] if known else pairs
    top = len(refinements) + 1
    warm_times = []
    for i, j in picks:
        warm = state.task(top - 1, (i, j))[1] if refinements else None
        warm_times.append(timed(state.task, top, (i, j), warm))
    costs["exact"] = float(np.mean(warm_times))
    cold = PairState(record, clouds)  # no certificates: what every pair of a brute force costs
    costs["exact_cold"] = sum(timed(cold.task, 1, p, None) for p in pairs) / len(pairs)
    return costs


def approx_cost(clouds: list, sample: int) -> float:
    """Seconds per pair of approxmatch (float32, CPU, one thread), in one batch of ``sample`` pairs."""
    x, y = np.stack(clouds[:sample]), np.stack(clouds[sample : 2 * sample])
    approxmatch(x[:1], y[:1], threads=1)
    return timed(lambda: approxmatch(x, y, threads=1)) / sample


def fit_power(ns: list[int], values: list[float]) -> tuple[float, float]:
    """``(a, b)`` of ``value = a N^b`` by least squares on logs (b = 0 where one N or a zero)."""
    v = np.asarray(values, dtype=float)
    if len(ns) < 2 or np.any(v <= 0):
        return float(np.mean(v)), 0.0
    b, loga = np.polyfit(np.log(ns), np.log(v), 1)
    return float(np.exp(loga)), float(b)


def predict(costs: dict, fits: dict, n_ref: int, n_gen: int) -> tuple[float, float]:
    """Core-seconds of the pruned and the brute-force run for ``n_ref`` vs ``n_gen`` shapes."""
    n = n_ref + n_gen
    total = n * (n - 1) / 2
    half = n / 2  # the fits are in houses a side
    pruned = costs["setup_per_shape"] * n + costs["bound0"] * n * n
    for level, (a, b) in fits.items():
        share = min(1.0, a * half**b)
        pruned += share * total * costs["exact" if level == "exact" else level]
    return pruned, total * costs["exact_cold"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="N = 40, 80 at 1024 points; 3 pairs a setting")
    ap.add_argument("--n", default="125,250,500,1000", help="houses a side, comma-separated")
    ap.add_argument("--points", default="1024,4096", help="points per house, comma-separated")
    ap.add_argument("--sample", type=int, default=8, help="pairs timed per cost")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    ns = [40, 80] if args.quick else [int(v) for v in args.n.split(",")]
    shares_points = [1024] if args.quick else [int(v) for v in args.points.split(",")]
    cost_points = sorted(set(shares_points) | {PAPER_POINTS})
    sample = 3 if args.quick else args.sample
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        hs = houses(int(2.3 * max(ns)) + 4, tmp, seed=args.seed)
        if len(hs) < 2 * max(ns):
            raise SystemExit(f"only {len(hs)} houses built for N = {max(ns)} a side")
        measured: dict = {}
        print(f"{'distance':10} {'points':>6} {'N':>5} {'pairs':>9} {'core s':>8}  share of pairs left by each bound")
        for variant in VARIANTS:
            for points in shares_points:
                for n in ns:
                    r = shares(hs, n, points, variant, tmp)
                    measured[(variant, points, n)] = r
                    left = ", ".join(f"{k} {v:.2%}" for k, v in r["shares"].items())
                    print(f"{variant:10} {points:>6} {n:>5} {r['total']:>9} {r['seconds']:>8.1f}  {left}", flush=True)
        costs: dict = {}
        known: dict = {}  # per variant, the pairs the pruned run at the largest N computed exactly
        for points in cost_points:  # ascending: a point count without its own runs takes the pairs of one with
            clouds = point_clouds(hs[: 2 * max(ns)], BenchConfig(points=points, progress=False))
            for variant in VARIANTS:
                if points in shares_points:
                    known[variant] = exact_indices(clouds, measured[(variant, points, max(ns))]["exact_pairs"])
                costs[(variant, points)] = c = unit_costs(clouds, variant, known.get(variant, []), sample, rng)
                print(f"cost, {variant}, {points} points (ms a pair): " + ", ".join(
                    f"{k} {v * 1e3:.3g}" for k, v in c.items()), flush=True)
            costs[("approxmatch", points)] = {"pair": approx_cost(clouds, max(2, sample))}
            print(f"cost, approxmatch float32 CPU, {points} points: {costs[('approxmatch', points)]['pair'] * 1e3:.3g} ms "
                  "a pair", flush=True)
    print(f"\nmeasured in {time.perf_counter() - t0:.0f} s of wall time. Share fits (share = a N^b, N houses a side):")
    rows = []
    for variant in VARIANTS:
        src = PAPER_POINTS if PAPER_POINTS in shares_points else shares_points[-1]
        levels = list(measured[(variant, src, ns[0])]["shares"])
        fits = {lv: fit_power(ns, [measured[(variant, src, n)]["shares"][lv] for n in ns]) for lv in levels}
        print(f"  {variant}, from {src} points: " + ", ".join(f"{lv} {a:.3g} N^{b:.2f}" for lv, (a, b) in fits.items()))
        pruned, brute = predict(costs[(variant, PAPER_POINTS)], fits, PAPER_REFERENCES, PAPER_SAMPLES)
        rows.append((variant, pruned, brute))
    n = PAPER_REFERENCES + PAPER_SAMPLES
    ordered = PAPER_REFERENCES * PAPER_SAMPLES + PAPER_REFERENCES * (PAPER_REFERENCES - 1) + PAPER_SAMPLES * (PAPER_SAMPLES - 1)
    rows.append(("approxmatch", None, ordered * costs[("approxmatch", PAPER_POINTS)]["pair"]))
    print(f"\nPredicted cost of the paper's protocol ({PAPER_SAMPLES} samples vs {PAPER_REFERENCES} references, "
          f"{PAPER_POINTS} points, {n * (n - 1) // 2:,} pairs; approxmatch {ordered:,} ordered pairs, never pruned):\n")
    head = "| distance | run | core-hours | " + " | ".join(f"wall h, {c} cores" for c in CORES) + " |"
    print(head)
    print("|" + "---|" * (3 + len(CORES)))
    for variant, pruned, brute in rows:
        for label, sec in (("pruned", pruned), ("brute force", brute)):
            if sec is None:
                continue
            h = sec / 3600
            print(f"| {variant} | {label} | {h:,.0f} | " + " | ".join(f"{h / c:,.1f}" for c in CORES) + " |")


if __name__ == "__main__":
    main()
