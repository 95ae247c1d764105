#!/usr/bin/env bash
# Issue 30's ablation of the auxiliary vertex head (transformer.vertex_head) and the exterior's box
# (transformer.footprint_input), at equal steps: the small preset's transformer from scratch, STEPS steps, on the
# frozen autoencoder of checkpoints/synthetic-small.pt and the 2,170 training houses of `hwire synth-plans -n 2400
# --seed 13` (the size table's data), six rows: the paper's model, with the head, with the geometry input, with
# both, with the box, with the box and the head. Each row: held-out loss (the token loss alone) on the first
# 128 test houses at half the steps and at the end, then N (32) samples at temperature 1, seed 0, counted by
# benchmarks/faults.py and benched against the 230 test houses at 2048 points. One thread each, two rows at a time.
#
#   bash scripts/vertex_head_ablation.sh [OUT] [STEPS]      (default runs/vhead, 500)
#   ONLY="paper head" N=64 bash scripts/vertex_head_ablation.sh runs/vhead-2000 2000   (some rows; N samples a row)
set -euo pipefail
OUT=${1:-runs/vhead}
STEPS=${2:-500}
ONLY=${ONLY:-}
N=${N:-32}
. "$(dirname "$0")/rows.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset"

# name | settings
ROWS=(
  "paper|"
  "head|transformer.vertex_head=0.25"
  "geometry|transformer.geometry_input=true"
  "geometry+head|transformer.geometry_input=true transformer.vertex_head=0.25"
  "footprint|transformer.footprint_input=true"
  "footprint+head|transformer.footprint_input=true transformer.vertex_head=0.25"
)

ablation_rows "${ROWS[@]}"
