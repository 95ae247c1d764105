#!/usr/bin/env bash
# Reproduces checkpoints/synthetic-planlift.pt: PlanLift's small preset (2,500 steps of 32 plans, the grid's 8
# symmetries as augmentation) on the plans of 6,000 synthetic RPLAN-format plans of seed 313 (5,417 training
# houses; a seed the shipped 3dwire checkpoint's test split, seed 13, never shares), then packed (float16).
# About 9 minutes of one CPU core (0.22 s a step; 30 minutes of wall clock on a busy 2-core machine). A killed
# run continues where it stopped.
#
#   bash scripts/train_planlift.sh [RUN_DIR]        (default runs/synthetic-planlift)
set -euo pipefail
HW=.venv/bin/hwire
OUT=${1:-runs/synthetic-planlift}
mkdir -p "$OUT"
. "$(dirname "$0")/plans.sh"
plans_dataset 6000 313 "$OUT/plans" "$OUT/dataset"
$HW train --model planlift --data "$OUT/dataset" -o "$OUT/run" --config small --resume -q
$HW pack "$OUT/run/planlift/last.pt" -o checkpoints/synthetic-planlift.pt \
  --note "dataset=hwire synth-plans -n 6000 --seed 313; hwire build-dataset --seed 313 (defaults)" \
  --note "recipe=bash scripts/train_planlift.sh"
