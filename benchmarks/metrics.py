"""hwire bench's exact, pruned metrics against the field's brute force, in one process.

    .venv/bin/python benchmarks/metrics.py [--n 128] [--points 2048] [--full] [--emd-n 500 --emd-points 1024]
                                           [--emd-check 24] [--w2sq-n 500] [--approx-pairs 64] [--device cuda]

Part 1 (CD): the same N samples vs N references. The baseline is a
PointFlow-style brute force: every pair's CD by a batched torch distance
matrix in float32, then COV / MMD / 1-NN from the full matrices. Ours: exact
float64 CD on k-d trees, only for the pairs the lower bounds cannot rule out.
With ``--full`` the baseline computes every pair (about 95 ms a pair at 2048
points here: an hour for 128 vs 128), and the script prints the largest
difference of every metric; without it the baseline's time is measured on a
random subset of the pairs and extrapolated (said so in the output). Our
CD values are also checked against a float64 brute force on up to 64 of
those pairs (target: within 1e-6 relative; the float32 baseline itself is
off by a few 1e-6).

Part 2: the wall time of every metric, EMD included (exact: shortest
augmenting paths, each matching proven optimal by its potentials), for
``--emd-n`` vs ``--emd-n`` houses at ``--emd-points`` points (0 to skip).

Part 3 (``--emd-check N``, 0 to skip): EMD for N vs N houses at
``--emd-points`` points, pruned (projection bound, then the two dual
certificates) against every pair exact, in the same run: the speed ratio and
the largest difference of every EMD metric (target: none).

Part 4 (``--w2sq-n N``, 0 to skip): exact EMD pruned, N vs N houses at
``--emd-points`` points, as W1 and as W2^2 (``--emd w2sq``): both wall times
and their ratio (target: W2^2 within 1.5x of W1).

Part 5 (``--approx-pairs P``, 0 to skip): PVD's approxmatch (float32, as the
CUDA kernel) on P pairs of houses at 1024 and 4096 points: pairs per second
on the CPU, and on ``--device cuda`` where given (then also CD by
``--device cuda`` against the CPU's exact CD, largest relative difference;
target within 1e-6); and the ratio of approxmatch to the exact W2^2 of the
same pairs at 256 points (median, max).

Part 6 (``--dask-n N``, 0 to skip): all metrics for N vs N houses at
``--emd-points`` points, in the process pool of ``--workers`` (default 2) and
on ``--scheduler local`` with as many worker processes, in the same run: both
wall times (the LocalCluster's start and stop included), their ratio (target:
within 1.15) and whether every metric is identical (target: yes, bit for bit);
``--dask-repeat R`` alternates the two R times and reports the median ratio.

``--n 0`` skips part 1.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from housewire_bench.chamfer import chamfer_bruteforce_torch, chamfer_distance
from housewire_bench.evaluate import BenchConfig, evaluate, point_clouds
from housewire_bench.inputs import load_wireframes
from housewire_bench.setmetrics import coverage, minimum_matching_distance, one_nn_accuracy
from housewire_data.build.house import BuildParams
from housewire_data.build.pool import DatasetOptions, build_dataset
from housewire_data.plans.synth import synth_plans


def houses(n_total: int, tmp: Path, seed: int) -> list:
    synth_plans(n_total, tmp / f"plans{seed}", seed=seed, progress=False)
    build_dataset(tmp / f"plans{seed}", tmp / f"ds{seed}", BuildParams(seed=seed), DatasetOptions(), progress=False)
    return load_wireframes(tmp / f"ds{seed}", split="all").houses


def brute_matrix(clouds: list, pairs: list, batch: int = 8) -> np.ndarray:
    import torch

    out = []
    for s in range(0, len(pairs), batch):
        b = pairs[s : s + batch]
        x = np.stack([clouds[i] for i, _ in b]).astype(np.float32)
        y = np.stack([clouds[j] for _, j in b]).astype(np.float32)
        out.append(chamfer_bruteforce_torch(x, y, dtype=torch.float32))
    return np.concatenate(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--points", type=int, default=2048)
    ap.add_argument("--full", action="store_true", help="brute-force every pair (slow) and compare every metric")
    ap.add_argument("--subset", type=int, default=256, help="pairs timed for the extrapolated baseline")
    ap.add_argument("--emd-n", type=int, default=500)
    ap.add_argument("--emd-points", type=int, default=1024)
    ap.add_argument("--emd-check", type=int, default=24, help="N vs N: pruned EMD against every pair exact")
    ap.add_argument("--w2sq-n", type=int, default=500, help="N vs N: pruned exact EMD as W1 and as W2^2")
    ap.add_argument("--approx-pairs", type=int, default=64, help="pairs timed for approxmatch")
    ap.add_argument("--device", default=None, help="also time approxmatch (and check CD) on this torch device")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--dask-n", type=int, default=0, help="N vs N: the process pool against --scheduler local")
    ap.add_argument("--dask-repeat", type=int, default=1, help="alternate the two this many times (median ratio)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if args.n:
            cd_part(args, tmp)
        if args.emd_n:
            hs2 = houses(2 * args.emd_n, tmp, seed=1)
            cfg2 = BenchConfig(points=args.emd_points, workers=args.workers, progress=True)
            t = time.perf_counter()
            m, info2 = evaluate(hs2[args.emd_n :], hs2[: args.emd_n], cfg2)
            dt = time.perf_counter() - t
            print(f"all metrics, {args.emd_n} vs {args.emd_n} houses at {args.emd_points} points: {dt:.0f} s "
                  f"(target: under 600 s); exact pairs: " + ", ".join(f"{k} {v['pairs_computed']}/{v['pairs_total']}" for k, v in info2.items()))
            print("  " + ", ".join(f"{k} {v:.3f}" for k, v in m.items()))
        if args.emd_check:
            k = args.emd_check
            hs3 = houses(2 * k, tmp, seed=2)
            res = {}
            for prune in (False, True):
                cfg3 = BenchConfig(points=args.emd_points, metrics=("emd",), workers=args.workers, prune=prune, progress=False)
                t = time.perf_counter()
                res[prune] = (*evaluate(hs3[k:], hs3[:k], cfg3), time.perf_counter() - t)
            (m_full, _, t_full), (m_pruned, i_pruned, t_pruned) = res[False], res[True]
            print(f"EMD, {k} vs {k} houses at {args.emd_points} points: every pair exact {t_full:.1f} s, pruned "
                  f"{t_pruned:.1f} s ({t_full / t_pruned:.1f}x faster; {i_pruned['emd']['pairs_computed']} of "
                  f"{i_pruned['emd']['pairs_total']} pairs exact, certificates {i_pruned['emd']['pairs_bounded']})")
            for key in m_full:
                print(f"  {key}: pruned {m_pruned[key]:.9f}, every pair {m_full[key]:.9f}, "
                      f"difference {abs(m_pruned[key] - m_full[key]):.3g}")

        if args.w2sq_n:
            k = args.w2sq_n
            hs4 = houses(2 * k, tmp, seed=3)
            times = {}
            for variant in ("w1", "w2sq"):
                cfg4 = BenchConfig(points=args.emd_points, metrics=("emd",), workers=args.workers, progress=False,
                                   emd_variant=variant)
                t = time.perf_counter()
                m4, i4 = evaluate(hs4[k:], hs4[:k], cfg4)
                times[variant] = time.perf_counter() - t
                print(f"EMD {variant}, {k} vs {k} houses at {args.emd_points} points, pruned: {times[variant]:.1f} s "
                      f"({i4['emd']['pairs_computed']} of {i4['emd']['pairs_total']} pairs exact); MMD-EMD "
                      f"{m4['MMD-EMD']:.4f}")
            print(f"w2sq / w1 time: {times['w2sq'] / times['w1']:.2f} (target: within 1.5)")
        if args.approx_pairs:
            approx_part(args, tmp)
        if args.dask_n:
            dask_part(args, tmp)


def dask_part(args, tmp: Path) -> None:
    """Part 6: the process pool against a LocalCluster of as many workers, same houses, same run;
    ``--dask-repeat R`` alternates the two R times (the machine's own speed drifts by 10 % between
    minutes here) and reports each pair's ratio and their median."""
    k, w = args.dask_n, args.workers or 2
    hs = houses(2 * k, tmp, seed=6)
    ratios, same = [], True
    for r in range(args.dask_repeat):
        res = {}
        for name, scheduler in (("process pool", None), ("--scheduler local", "local")):
            cfg = BenchConfig(points=args.emd_points, workers=w, progress=False, scheduler=scheduler)
            t = time.perf_counter()
            m, _ = evaluate(hs[k:], hs[:k], cfg)
            res[name] = (m, time.perf_counter() - t)
            print(f"all metrics, {k} vs {k} houses at {args.emd_points} points, {name} of {w} workers: "
                  f"{res[name][1]:.1f} s", flush=True)
        (m_pool, t_pool), (m_dask, t_dask) = res["process pool"], res["--scheduler local"]
        same &= all(m_pool[key] == m_dask[key] for key in m_pool) and m_pool.keys() == m_dask.keys()
        ratios.append(t_dask / t_pool)
        print(f"--scheduler local / process pool wall time: {ratios[-1]:.3f}", flush=True)
    print(f"--scheduler local / process pool wall time, median of {len(ratios)}: {float(np.median(ratios)):.3f} "
          f"(target: within 1.15); metrics identical: {same}")


def cd_part(args, tmp: Path) -> None:
    """Part 1: exact pruned CD against the float32 brute force."""
    n = args.n
    hs = houses(2 * n, tmp, seed=0)
    ref, gen = hs[:n], hs[n : 2 * n]
    cfg = BenchConfig(points=args.points, metrics=("cd",), workers=args.workers, progress=False)
    t = time.perf_counter()
    ours, info = evaluate(gen, ref, cfg)
    t_ours = time.perf_counter() - t
    clouds = point_clouds(ref + gen, cfg)
    N = 2 * n
    all_pairs = [(i, j) for i in range(N) for j in range(i + 1, N)]
    print(f"CD, {n} vs {n} houses at {args.points} points: ours {t_ours:.1f} s "
          f"({info['cd']['pairs_computed']} of {info['cd']['pairs_total']} pairs exact)")
    if args.full:
        brute_matrix(clouds, all_pairs[:8])  # warm up torch before timing
        t = time.perf_counter()
        vals = brute_matrix(clouds, all_pairs)
        t_brute = time.perf_counter() - t
        d = np.zeros((N, N))
        for (i, j), v in zip(all_pairs, vals):
            d[i, j] = d[j, i] = v
        m_rr, m_gg, m_gr = d[:n, :n], d[n:, n:], d[n:, :n]
        base = {"COV-CD": coverage(m_gr), "MMD-CD": minimum_matching_distance(m_gr) * 1e3,
                "1-NN-CD": one_nn_accuracy(m_rr, m_gg, m_gr)}
        label = "measured on every pair"
    else:
        rng = np.random.default_rng(0)
        sub = [all_pairs[k] for k in rng.choice(len(all_pairs), size=min(args.subset, len(all_pairs)), replace=False)]
        brute_matrix(clouds, sub[:8])  # warm up torch (thread pool, allocator) before timing
        t = time.perf_counter()
        vals = brute_matrix(clouds, sub)
        t_brute = (time.perf_counter() - t) * len(all_pairs) / len(sub)
        base = None
        label = f"extrapolated from {len(sub)} timed pairs"
    exact = np.array([chamfer_distance(clouds[i], clouds[j]) for i, j in (all_pairs if args.full else sub)][: len(vals)])
    rel = float(np.max(np.abs(vals - exact) / np.maximum(exact, 1e-300)))
    print(f"brute force (torch float32, every pair): {t_brute:.1f} s ({label})")
    print(f"speed ratio: {t_brute / t_ours:.1f}x faster (target: at least 30x)")
    print(f"largest relative difference of a CD value, float32 brute force vs exact float64: {rel:.2e}")
    # our values against an independent float64 brute force (torch), on up to 64 of those pairs
    checked = (all_pairs if args.full else sub)[:64]
    b64 = np.concatenate([chamfer_bruteforce_torch(np.stack([clouds[i] for i, _ in checked[s : s + 8]]),
                                                   np.stack([clouds[j] for _, j in checked[s : s + 8]]))
                          for s in range(0, len(checked), 8)])
    rel64 = float(np.max(np.abs(exact[: len(b64)] - b64) / np.maximum(b64, 1e-300)))
    print(f"largest relative difference of our CD values vs a float64 brute force ({len(b64)} pairs): "
          f"{rel64:.2e} (target: within 1e-6)")
    if base is not None:
        for k, v in base.items():
            print(f"  {k}: ours {ours[k]:.6f}, brute force {v:.6f}, difference {abs(ours[k] - v):.3g}")


def approx_part(args, tmp: Path) -> None:
    """Part 5: approxmatch pairs per second; its ratio to exact W2^2; CD on the device."""
    from housewire_bench.approxmatch import approxmatch
    from housewire_bench.emd import emd_w2sq

    p = args.approx_pairs
    hs = houses(2 * p, tmp, seed=4)
    devices = ["cpu"] + ([args.device] if args.device and args.device != "cpu" else [])
    for points in (1024, 4096):
        clouds = point_clouds(hs, BenchConfig(points=points, progress=False))
        x, y = np.stack(clouds[:p]), np.stack(clouds[p:])
        for dev in devices:
            approxmatch(x[:2], y[:2], device=dev)  # warm up
            t = time.perf_counter()
            approxmatch(x, y, device=dev)
            dt = time.perf_counter() - t
            print(f"approxmatch float32 on {dev}, {points} points: {p / dt:.1f} pairs/s ({p} pairs, {dt:.1f} s)")
        if len(devices) > 1:
            cpu = np.array([chamfer_distance(a, b) for a, b in zip(x, y)])
            gpu = chamfer_bruteforce_torch(x, y, device=args.device)
            rel = float(np.max(np.abs(gpu - cpu) / cpu))
            print(f"CD --device {args.device} against the CPU's exact CD, {points} points: largest relative "
                  f"difference {rel:.2e} (target: within 1e-6)")
    clouds = point_clouds(hs, BenchConfig(points=256, progress=False))
    q = min(p, 32)
    am = approxmatch(np.stack(clouds[:q]), np.stack(clouds[p : p + q]))
    ratio = am / np.array([emd_w2sq(clouds[i], clouds[p + i]) for i in range(q)])
    print(f"approxmatch / exact w2sq at 256 points, {q} pairs: median {np.median(ratio):.3f}, max {ratio.max():.3f}")


if __name__ == "__main__":
    main()
