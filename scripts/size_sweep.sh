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
OUT=${1:-runs/size}
BUDGET=${2:-900}
. "$(dirname "$0")/rows.sh"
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
  local name sps sets steps
  IFS='|' read -r name sps sets <<<"$1"
  steps=$(python3 -c "print(max(200, int($BUDGET / $sps)))")
  # shellcheck disable=SC2086  # the settings, one word each
  train_row "$OUT/$name" "$OUT/dataset" "$steps" "$(python3 -c "print(max(50, $steps // 6))")" $sets
  heldout_table "$OUT/$name" "$OUT/dataset"
}

two_at_a_time run_row "${ROWS[@]}"
{
  printf "row\tsteps\tminutes\tloss\taccuracy\n"
  for row in "${ROWS[@]}"; do
    name=${row%%|*}
    tail -1 "$OUT/$name/table.tsv" | awk -v n="$name" '{printf "%s\t%d\t%.1f\t%s\t%s\n", n, $1, $2 / 60, $3, $4}'
  done
} > "$OUT/summary.tsv"
cat "$OUT/summary.tsv"
