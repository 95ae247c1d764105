#!/usr/bin/env bash
# Issue 30's size table: which transformer width, depth and fine-stage context pays on a CPU, judged by held-out
# loss per CPU-minute, not per step. Every row trains the transformer alone, from scratch, on the frozen
# autoencoder of checkpoints/synthetic-small.pt (so every row reads the same codes), on the 2,170 training houses
# of `hwire synth-plans -n 2400 --seed 13` (the shipped checkpoint's), one thread each, two rows at a time, for
# about the same CPU budget (steps = BUDGET / the row's measured seconds a step; one cosine schedule over them).
# Snapshots every SNAP steps; each is scored by teacher-forced loss on the first 128 test houses of that dataset.
# Writes OUT/ROW/table.tsv (step, seconds, loss, accuracy) per row and OUT/summary.tsv. A killed sweep continues.
#
#   bash scripts/size_sweep.sh [OUT] [BUDGET_SECONDS]      (default runs/size, 900: 15 minutes a row)
set -euo pipefail
HW=${HW:-.venv/bin/hwire}
PY=${PY:-.venv/bin/python}
OUT=${1:-runs/size}
BUDGET=${2:-900}
CKPT=checkpoints/synthetic-small.pt
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
mkdir -p "$OUT"
. "$(dirname "$0")/plans.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset"

# name | seconds a step on one thread (measured: `hwire train transformer --steps 12`, two at a time, this 2-core machine, 2026-12-22) | settings
ROWS=(
  "d128-l4-c8|0.80|"
  "d128-l4-c0|0.54|transformer.fine_context=0"
  "d128-l2-c8|0.64|transformer.coarse_depth=2"
  "d128-l8-c8|1.09|transformer.coarse_depth=8"
  "d192-l4-c8|1.31|transformer.dim=192 transformer.heads=6"
  "d256-l4-c8|2.26|transformer.dim=256 transformer.heads=8"
)

run_row() {
  local name=$1 sps=$2 sets=$3 dir="$OUT/$1"
  local steps snap args=()
  steps=$(python3 -c "print(max(200, int($BUDGET / $sps)))")
  snap=$(python3 -c "print(max(50, $steps // 6))")
  for s in $sets; do args+=(--set "$s"); done
  if [ -f "$dir/transformer/last.pt" ]; then  # a killed row goes on (a finished one trains nothing)
    nice -n 10 $HW train transformer --data "$OUT/dataset" -o "$dir" --steps "$steps" --resume -q
  else
    nice -n 10 $HW train transformer --data "$OUT/dataset" -o "$dir" --config small --autoencoder "$CKPT" \
      --steps "$steps" --set train_transformer.snapshot_every="$snap" "${args[@]}" -q
  fi
  nice -n 10 $PY - "$dir" "$OUT/dataset" <<'EOF'
import csv, sys
from pathlib import Path
from housewire_model.heldout import heldout_loss
run, data = Path(sys.argv[1]), Path(sys.argv[2])
seconds = {}
with open(run / "transformer" / "log.csv", newline="") as f:
    for r in csv.DictReader(f):
        if r.get("seconds"):
            seconds[int(r["step"])] = float(r["seconds"])
points = sorted(run.glob("transformer/snapshots/step-*.pt")) + [run / "transformer" / "last.pt"]
rows = []
for ck in points:
    h = heldout_loss(ck, data, "test", n=128)
    step = max(seconds) if ck.name == "last.pt" else int(ck.stem.split("-")[1])
    sec = seconds[min(seconds, key=lambda s: abs(s - step))]  # its own row, else the nearest logged
    rows.append((step, sec, h.loss, 100 * h.accuracy))
with open(run / "table.tsv", "w") as f:
    f.write("step\tseconds\tloss\taccuracy\n")
    for r in sorted(set(rows)):
        f.write("%d\t%.0f\t%.4f\t%.2f\n" % r)
EOF
}

i=0
for row in "${ROWS[@]}"; do
  IFS='|' read -r name sps sets <<<"$row"
  run_row "$name" "$sps" "$sets" > "$OUT/$name.log" 2>&1 &
  i=$((i + 1))
  if (( i % 2 == 0 )); then wait; fi
done
wait
{
  printf "row\tsteps\tminutes\tloss\taccuracy\n"
  for row in "${ROWS[@]}"; do
    name=${row%%|*}
    tail -1 "$OUT/$name/table.tsv" | awk -v n="$name" '{printf "%s\t%d\t%.1f\t%s\t%s\n", n, $1, $2 / 60, $3, $4}'
  done
} > "$OUT/summary.tsv"
cat "$OUT/summary.tsv"
