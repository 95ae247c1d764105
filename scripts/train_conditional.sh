#!/usr/bin/env bash
# Reproduces checkpoints/synthetic-small-conditional.pt in three stages, on plans built with --roof mixed (hip, gable or
# mansard per plan):
#  1. 2,400 synthetic plans (seed 13); the small preset trained conditionally from scratch (4,000 + 4,000 steps: the
#     autoencoder on the mixed roofs, then the transformer with room-type tokens and the condition as prefix
#     embeddings), without transformer.remaining_counts (which --conditional now turns on).
#  2. 12,000 more plans (seed 113: 10,848 training houses); the transformer of stage 1 at step 3,000 trained on for
#     4,000 steps at a peak rate of 1e-3 (hwire train transformer --init), its autoencoder kept.
#  3. That transformer with transformer.remaining_counts (each segment reads the rooms still to come), 5,000 steps at a
#     peak rate of 1e-3 on the same houses. The shipped checkpoint got there in two runs: 2,000 steps of a 3,000-step
#     schedule with the coarse-input table alone (an earlier form of the option), then 3,000 steps with both tables;
#     this single run is the same recipe in the option's final form, not the same bytes.
# About 3.5 hours beside another training on the 2-core CPU; a killed run continues where it stopped. Then 64 houses
# for each of two conditions, with and without --cap-rooms, checked and drawn, and the last checkpoint packed (float16).
#
#   bash scripts/train_conditional.sh [RUN_DIR]        (default runs/synthetic-small-conditional)
set -euo pipefail
HW=.venv/bin/hwire
PY=.venv/bin/python
OUT=${1:-runs/synthetic-small-conditional}
A="three bedrooms, two bathrooms and a gable roof"
B="two bedrooms, one bathroom and a mansard roof"
mkdir -p "$OUT"
. "$(dirname "$0")/plans.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset" --roof mixed
$HW train --conditional --data "$OUT/dataset" -o "$OUT/run" --config small --steps 4000 --resume -q \
  --set transformer.remaining_counts=false
plans_dataset 12000 113 "$OUT/more-plans" "$OUT/more" --roof mixed
$HW train transformer --conditional --data "$OUT/more" -o "$OUT/run2" --init "$OUT/run/transformer/snapshots/step-003000.pt" \
  --set transformer.remaining_counts=false --set train_transformer.lr=1e-3 --steps 4000 --resume -q
$HW train transformer --conditional --data "$OUT/more" -o "$OUT/run3" --init "$OUT/run2/transformer/last.pt" \
  --set train_transformer.lr=1e-3 --steps 5000 --resume -q
for cap in "" --cap-rooms; do
  for c in a b; do
    text=$A; [ $c = b ] && text=$B
    $HW sample --checkpoint "$OUT/run3" -n 64 --batch 16 --condition "$text" -o "$OUT/samples-$c$cap" --seed 0 \
      --overwrite -q $cap
    $HW bench "$OUT/samples-$c$cap" --conditions --json "$OUT/conditions-$c$cap.json"
  done
done
$PY scripts/conditions_figure.py "$OUT/samples-a--cap-rooms" "$OUT/samples-b--cap-rooms" -n 4 -o docs/img/conditions.png
$HW pack "$OUT/run3/transformer/last.pt" -o checkpoints/synthetic-small-conditional.pt \
  --note "dataset=hwire synth-plans -n 12000 --seed 113; hwire build-dataset --seed 113 --roof mixed" \
  --note "recipe=bash scripts/train_conditional.sh"
