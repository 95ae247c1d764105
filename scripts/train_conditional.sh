#!/usr/bin/env bash
# Reproduces checkpoints/synthetic-small-conditional.pt: the 2,400 synthetic plans of the shipped checkpoint (seed 13)
# built with --roof mixed (hip, gable or mansard per plan), the shipped transformer extended by room-type tokens and a
# condition (hwire train transformer --conditional --init: its frozen autoencoder, its weights to start from), trained
# at lr 1e-3 (a killed run continues where it stopped), then two conditions sampled, checked, drawn and the last
# checkpoint packed (float16).
#
#   bash scripts/train_conditional.sh [RUN_DIR] [STEPS]        (default runs/synthetic-small-conditional, 600)
set -euo pipefail
HW=.venv/bin/hwire
PY=.venv/bin/python
OUT=${1:-runs/synthetic-small-conditional}
STEPS=${2:-600}
A="three bedrooms, two bathrooms and a gable roof"
B="two bedrooms, one bathroom and a mansard roof"
mkdir -p "$OUT"
[ -f "$OUT/plans/.done" ] || { $HW synth-plans -n 2400 -o "$OUT/plans" --seed 13 2>/dev/null && touch "$OUT/plans/.done"; }
$HW build-dataset "$OUT/plans" -o "$OUT/dataset" --seed 13 --roof mixed 2>/dev/null
R=""
[ -f "$OUT/run/transformer/last.pt" ] && R="--resume"
$HW train transformer --conditional --init checkpoints/synthetic-small.pt --data "$OUT/dataset" -o "$OUT/run" \
  --steps "$STEPS" -q $R --set train_transformer.lr=1e-3 --set train_transformer.warmup_steps=20 \
  --set train_transformer.checkpoint_every=10 --set train_transformer.snapshot_every=0
$HW sample --checkpoint "$OUT/run" -n 16 --batch 8 --condition "$A" -o "$OUT/samples-a" --overwrite -q
$HW sample --checkpoint "$OUT/run" -n 16 --batch 8 --condition "$B" -o "$OUT/samples-b" --overwrite -q
$HW bench "$OUT/samples-a" --conditions --json "$OUT/conditions-a.json"
$HW bench "$OUT/samples-b" --conditions --json "$OUT/conditions-b.json"
$PY scripts/conditions_figure.py "$OUT/samples-a" "$OUT/samples-b" -n 4 -o docs/img/conditions.png
$HW pack "$OUT/run/transformer/last.pt" -o checkpoints/synthetic-small-conditional.pt \
  --note "dataset=hwire synth-plans -n 2400 --seed 13; hwire build-dataset --seed 13 --roof mixed" \
  --note "init=checkpoints/synthetic-small.pt (its autoencoder frozen, its transformer extended)" \
  --note "recipe=bash scripts/train_conditional.sh"
