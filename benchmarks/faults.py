"""What keeps generated houses apart from real ones, part by part (housewire_bench.faults).

    .venv/bin/python benchmarks/faults.py INPUT [INPUT ...] [--split test] [--tol 1e-3] [--pool] [--json OUT]

For each input (a samples folder, a dataset, a shard or published-layout
files; a dataset is read at ``--split``, default its test split) it prints the
houses read, the share of dangling vertices (one segment) among the vertices
of the exterior walls, of the room walls and of the roof, the share of
exterior and room wall segments that are not axis-aligned, the mean roof
segments per house, and the share of room-wall vertices (and of houses with
any) outside the exterior walls' bounding box; ``--pool`` adds a row of all
inputs' houses together. Built houses score 0 on every share; the README's
numbers for the shipped checkpoint come from here:

    .venv/bin/python benchmarks/faults.py s256 DS1013
    .venv/bin/python benchmarks/faults.py completions/* --pool
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from housewire_bench.faults import PARTS, WALLS, fault_summary
from housewire_data.format.open import input_kind, open_houses

__all__ = ["main"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("inputs", nargs="+", type=Path)
    ap.add_argument("--split", default="test", help="a dataset's split (all for every one)")
    ap.add_argument("--tol", type=float, default=1e-3, help="how far outside the exterior's box counts")
    ap.add_argument("--pool", action="store_true", help="a last row of every input's houses together")
    ap.add_argument("--json", type=Path, default=None, help="write the summaries here too")
    args = ap.parse_args()
    rows, pooled = {}, []

    def row(name: str, houses: list) -> None:
        s = rows[name] = fault_summary(houses, args.tol)
        print(f"{name:32} {s['houses']:>6}  " + "  ".join(f"{s['dangling_pct'][p]:>12.1f}%" for p in PARTS)
              + "  " + "  ".join(f"{s['off_axis_pct'][p]:>11.1f}%" for p in WALLS)
              + f"  {s['roof_segments']:>9.1f}  {s['rooms_outside_pct']:>8.1f}%  {s['houses_with_rooms_outside_pct']:>8.1f}%")

    print(f"{'input':32} {'houses':>6}  " + "  ".join(f"{p + ' dangl.':>13}" for p in PARTS)
          + "  " + "  ".join(f"{p[:4] + ' off-axis':>12}" for p in WALLS)
          + f"  {'roof segs':>9}  {'rooms out':>9}  {'houses w/':>9}")
    for path in args.inputs:
        houses = list(open_houses(path, args.split if input_kind(path) == "dataset" else None))
        pooled += houses
        row(str(path), houses)
    if args.pool:
        row("pooled", pooled)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
