#!/usr/bin/env bash
# Issue 30's candidate recipe for checkpoints/synthetic-small.pt: the small preset with the geometry input
# (transformer.geometry_input) from the first step, on today's synthetic plans, in one schedule a stage:
#  1. 2,400 synthetic plans (seed 13; 2,170 training houses, the same test split as the shipped checkpoint's);
#     the autoencoder, 4,000 steps (about 45 minutes on one core).
#  2. 12,000 plans (seed 113: 10,848 training houses); the transformer from scratch on that autoencoder's codes,
#     6,000 steps in one cosine schedule (about 0.75 s of CPU a step on one core).
# Then its held-out loss at every snapshot (1,000 steps apart) on 128 test houses of stage 1, and 256 samples at
# temperature 1 (seed 0) benched at 2048 points against stage 1's 230 test houses, with benchmarks/faults.py.
# A killed run continues where it stopped. Not packed: it is shipped only where it beats synthetic-small.pt.
#
#   bash scripts/train_geometry.sh [RUN_DIR]        (default runs/geo)
set -euo pipefail
HW=.venv/bin/hwire
PY=.venv/bin/python
OUT=${1:-runs/geo}
mkdir -p "$OUT"
. "$(dirname "$0")/plans.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset"
$HW train autoencoder --data "$OUT/dataset" -o "$OUT/run" --config small --steps 4000 --resume -q
plans_dataset 12000 113 "$OUT/more-plans" "$OUT/more"
$HW train transformer --data "$OUT/more" -o "$OUT/tf" --config small --autoencoder "$OUT/run/autoencoder/last.pt" \
  --set transformer.geometry_input=true --steps 6000 --resume -q
for ck in "$OUT"/tf/transformer/snapshots/step-*.pt "$OUT/tf/transformer/last.pt"; do
  $PY -c "import sys; from housewire_model.heldout import heldout_loss as h; r = h(sys.argv[1], sys.argv[2], n=128); \
print(sys.argv[1], round(r.loss, 4), round(100 * r.accuracy, 2))" "$ck" "$OUT/dataset"
done | tee "$OUT/heldout.txt"
$HW sample --checkpoint "$OUT/tf/transformer/last.pt" -n 256 -o "$OUT/s256" --seed 0 --temperature 1.0 --overwrite -q
$HW bench "$OUT/s256" --reference "$OUT/dataset" --split test --points 2048 --metrics cd,cvp,kld --json "$OUT/bench.json"
$PY benchmarks/faults.py "$OUT/s256" --json "$OUT/faults.json"
