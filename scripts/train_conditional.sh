#!/usr/bin/env bash
# Reproduces checkpoints/synthetic-small-conditional.pt: the 2,400 synthetic plans of the shipped checkpoint (seed 13)
# built with --roof mixed (hip, gable or mansard per plan), the small preset trained conditionally from scratch
# (hwire train --conditional, 4,000 + 4,000 steps: the autoencoder on the mixed roofs, then the transformer with
# room-type tokens and the condition as prefix embeddings; about 2 hours beside another training on the 2-core CPU, a killed run continues where
# it stopped), then two conditions sampled, checked, drawn and the last checkpoint packed (float16).
#
#   bash scripts/train_conditional.sh [RUN_DIR]        (default runs/synthetic-small-conditional)
set -euo pipefail
HW=.venv/bin/hwire
PY=.venv/bin/python
OUT=${1:-runs/synthetic-small-conditional}
A="three bedrooms, two bathrooms and a gable roof"
B="two bedrooms, one bathroom and a mansard roof"
mkdir -p "$OUT"
[ -f "$OUT/plans/.done" ] || { $HW synth-plans -n 2400 -o "$OUT/plans" --seed 13 2>/dev/null && touch "$OUT/plans/.done"; }
$HW build-dataset "$OUT/plans" -o "$OUT/dataset" --seed 13 --roof mixed 2>/dev/null
$HW train --conditional --data "$OUT/dataset" -o "$OUT/run" --config small --steps 4000 --resume -q
$HW sample --checkpoint "$OUT/run" -n 16 --batch 8 --condition "$A" -o "$OUT/samples-a" --seed 0 --overwrite -q
$HW sample --checkpoint "$OUT/run" -n 16 --batch 8 --condition "$B" -o "$OUT/samples-b" --seed 0 --overwrite -q
$HW bench "$OUT/samples-a" --conditions --json "$OUT/conditions-a.json"
$HW bench "$OUT/samples-b" --conditions --json "$OUT/conditions-b.json"
$PY scripts/conditions_figure.py "$OUT/samples-a" "$OUT/samples-b" -n 4 -o docs/img/conditions.png
$HW pack "$OUT/run/transformer/last.pt" -o checkpoints/synthetic-small-conditional.pt \
  --note "dataset=hwire synth-plans -n 2400 --seed 13; hwire build-dataset --seed 13 --roof mixed" \
  --note "recipe=bash scripts/train_conditional.sh"
