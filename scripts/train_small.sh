#!/usr/bin/env bash
# Reproduces checkpoints/synthetic-small.pt: 2,400 synthetic plans (seed 13), built with the defaults
# (hip roofs, semantic order, 9:1 split), the small preset trained for 4,000 + 4,000 steps on the 2,170 training houses
# (about 1 hour on an idle 2-core CPU, 2 hours shared; a killed run continues where it stopped), the learning curve of
# its snapshots benched against the 230 test houses, and the last checkpoint packed (float16).
#
#   bash scripts/train_small.sh [RUN_DIR]        (default runs/synthetic-small)
set -euo pipefail
HW=.venv/bin/hwire
PY=.venv/bin/python
OUT=${1:-runs/synthetic-small}
mkdir -p "$OUT"
[ -f "$OUT/plans/.done" ] || { $HW synth-plans -n 2400 -o "$OUT/plans" --seed 13 2>/dev/null && touch "$OUT/plans/.done"; }
$HW build-dataset "$OUT/plans" -o "$OUT/dataset" --seed 13 2>/dev/null
$PY benchmarks/learning_curve.py --train --data "$OUT/dataset" --run "$OUT/run" --config small --steps 4000 -n 64 --points 2048
$HW pack "$OUT/run/transformer/last.pt" -o checkpoints/synthetic-small.pt \
  --note "dataset=hwire synth-plans -n 2400 --seed 13; hwire build-dataset --seed 13 (defaults)" \
  --note "recipe=bash scripts/train_small.sh"
