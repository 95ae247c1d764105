#!/usr/bin/env bash
# make demo: the main job on the built-in default (synthetic RPLAN-format plans).
set -euo pipefail
HW=.venv/bin/hwire
OUT=demo
mkdir -p "$OUT"
echo "== 200 synthetic RPLAN-format plans"
$HW synth-plans -n 200 -o "$OUT/plans" --seed 0
$HW validate -q "$OUT/plans"
$HW render-plan "$OUT/plans" --grid 12 -o "$OUT/plans.png"
echo "== build the dataset (hip roofs, semantic order, 9:1 split)"
$HW build-dataset "$OUT/plans" -o "$OUT/dataset" --seed 0
$HW validate -q "$OUT/dataset"
$HW info "$OUT/dataset"
$HW render "$OUT/dataset" --split train --grid 9 -o "$OUT/houses.png"
REF=../shared/reference/official_npz
if [ -d "$REF" ]; then
  echo "== the published samples, for comparison"
  $HW import-official "$REF" -o "$OUT/official"
  $HW render "$OUT/official" --grid 6 -o "$OUT/official.png"
fi
echo "== done: pictures in $OUT/plans.png, $OUT/houses.png"
