#!/usr/bin/env bash
# Issue 30: a causal decoder (autoencoder.causal_decoder), so that the transformer's samples decode segment by
# segment as they are drawn and the geometry input can read each segment's position at once (geometry_lag 0).
#  1. The small preset's autoencoder with the causal decoder, 4,000 steps on the 2,170 training houses of
#     `hwire synth-plans -n 2400 --seed 13` (the shipped autoencoder's recipe and data, its decoder the paper's).
#  2. The small preset's transformer from scratch on its frozen codes, STEPS steps, in rows as
#     scripts/vertex_head_ablation.sh trains them (its "paper" row, on the shipped autoencoder, is the control):
#     on the causal codes alone, with the geometry input at lag 0, and with the vertex head too. Each row: held-out
#     loss on the first 128 test houses, then N samples at temperature 1, seed 0, counted by benchmarks/faults.py
#     and benched against the 230 test houses at 2048 points. One thread each, two rows at a time.
#
#   bash scripts/causal_decoder_ablation.sh [OUT] [STEPS]      (default runs/causal, 2000)
#   ONLY="causal causal+geometry" N=64 bash scripts/causal_decoder_ablation.sh     (some rows; N samples a row)
set -euo pipefail
OUT=${1:-runs/causal}
STEPS=${2:-2000}
ONLY=${ONLY:-}
N=${N:-64}
CKPT=$OUT/ae/autoencoder/last.pt
. "$(dirname "$0")/rows.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset"
nice -n 10 $HW train autoencoder --data "$OUT/dataset" -o "$OUT/ae" --config small \
  --set autoencoder.causal_decoder=true --steps 4000 --resume -q

# name | settings
ROWS=(
  "causal|"
  "causal+geometry|transformer.geometry_input=true transformer.geometry_lag=0"
  "causal+geometry+head|transformer.geometry_input=true transformer.geometry_lag=0 transformer.vertex_head=0.25"
)

ablation_rows "${ROWS[@]}"
