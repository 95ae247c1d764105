#!/usr/bin/env bash
# make demo: the main job on the built-in default. Grows with the pipeline.
set -euo pipefail
HW=.venv/bin/hwire
OUT=demo
mkdir -p "$OUT"
$HW synth-plans -n 200 -o "$OUT/plans" --seed 0
$HW validate "$OUT/plans"
$HW render-plan "$OUT/plans" --grid 12 -o "$OUT/plans.png"
REF=../shared/reference/official_npz
if [ -d "$REF" ]; then
  $HW validate "$REF"
  $HW import-official "$REF" -o "$OUT/official"
  $HW info "$OUT/official"
  $HW render "$OUT/official" --grid 6 -o "$OUT/official.png"
fi
