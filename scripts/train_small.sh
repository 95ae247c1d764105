#!/usr/bin/env bash
# Reproduces checkpoints/synthetic-small.pt in three stages.
#  1. 2,400 synthetic plans (seed 13), built with the defaults (hip roofs, semantic order, 9:1 split); the small
#     preset trained for 4,000 + 4,000 steps on their 2,170 training houses (about 1 hour on an idle 2-core CPU).
#     Its held-out loss is lowest at transformer step 3,000: after that it memorizes its 2,170 houses.
#  2. 12,000 more plans (seed 113: 10,848 training houses, five times as many); the transformer of stage 1 at step
#     3,000 trained on for 4,000 steps at a peak rate of 1e-3 (hwire train transformer --init), its autoencoder kept.
#  3. 12,000 more plans again (seed 213: 10,802 training houses); the transformer of stage 2 trained on for 4,000 more
#     steps at a peak rate of 1e-3, its autoencoder kept.
# Then the learning curve of each stage (64 samples at every 1,000 steps, benched against stage 1's 230 test houses,
# with the held-out loss), and the last checkpoint packed (float16). A killed run continues where it stopped.
#
#   bash scripts/train_small.sh [RUN_DIR]        (default runs/synthetic-small)
set -euo pipefail
HW=.venv/bin/hwire
PY=.venv/bin/python
OUT=${1:-runs/synthetic-small}
mkdir -p "$OUT"
. "$(dirname "$0")/plans.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset"
$HW train --data "$OUT/dataset" -o "$OUT/run" --config small --steps 4000 --resume -q
plans_dataset 12000 113 "$OUT/more-plans" "$OUT/more"
$HW train transformer --data "$OUT/more" -o "$OUT/run2" --init "$OUT/run/transformer/snapshots/step-003000.pt" \
  --set train_transformer.lr=1e-3 --steps 4000 --resume -q
plans_dataset 12000 213 "$OUT/more2-plans" "$OUT/more2"
$HW train transformer --data "$OUT/more2" -o "$OUT/run3" --init "$OUT/run2/transformer/last.pt" \
  --set train_transformer.lr=1e-3 --steps 4000 --resume -q
$PY benchmarks/learning_curve.py --run "$OUT/run" --reference "$OUT/dataset" -n 64 --points 2048
$PY benchmarks/learning_curve.py --run "$OUT/run2" --reference "$OUT/dataset" -n 64 --points 2048
$PY benchmarks/learning_curve.py --run "$OUT/run3" --reference "$OUT/dataset" -n 64 --points 2048
$HW pack "$OUT/run3/transformer/last.pt" -o checkpoints/synthetic-small.pt \
  --note "dataset=hwire synth-plans -n 12000 --seed 213; hwire build-dataset --seed 213 (defaults)" \
  --note "started_from=stage 2: the small preset's transformer at step 3000 on hwire synth-plans -n 2400 --seed 13, then 4000 steps on hwire synth-plans -n 12000 --seed 113" \
  --note "recipe=bash scripts/train_small.sh"
