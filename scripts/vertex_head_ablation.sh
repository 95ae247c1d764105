#!/usr/bin/env bash
# Issue 30's ablation of the auxiliary vertex head (transformer.vertex_head), at equal steps: the small preset's
# transformer from scratch, STEPS steps, on the frozen autoencoder of checkpoints/synthetic-small.pt and the 2,170
# training houses of `hwire synth-plans -n 2400 --seed 13` (the size table's data), four rows: the paper's model,
# with the head, with the geometry input, with both. Each row: held-out loss (the token loss alone) on the first
# 128 test houses at half the steps and at the end, then N (32) samples at temperature 1, seed 0, counted by
# benchmarks/faults.py and benched against the 230 test houses at 2048 points. One thread each, two rows at a time.
#
#   bash scripts/vertex_head_ablation.sh [OUT] [STEPS]      (default runs/vhead, 500)
#   ONLY="paper head" N=64 bash scripts/vertex_head_ablation.sh runs/vhead-2000 2000   (some rows; N samples a row)
set -euo pipefail
HW=${HW:-.venv/bin/hwire}
PY=${PY:-.venv/bin/python}
OUT=${1:-runs/vhead}
STEPS=${2:-500}
ONLY=${ONLY:-}
N=${N:-32}
CKPT=checkpoints/synthetic-small.pt
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
mkdir -p "$OUT"
. "$(dirname "$0")/plans.sh"
plans_dataset 2400 13 "$OUT/plans" "$OUT/dataset"

# name | settings
ROWS=(
  "paper|"
  "head|transformer.vertex_head=0.25"
  "geometry|transformer.geometry_input=true"
  "geometry+head|transformer.geometry_input=true transformer.vertex_head=0.25"
)

run_row() {
  local name=$1 sets=$2 dir="$OUT/$1" args=()
  for s in $sets; do args+=(--set "$s"); done
  if [ -f "$dir/transformer/last.pt" ]; then  # a killed row goes on (a finished one trains nothing)
    nice -n 10 $HW train transformer --data "$OUT/dataset" -o "$dir" --steps "$STEPS" --resume -q
  else
    nice -n 10 $HW train transformer --data "$OUT/dataset" -o "$dir" --config small --autoencoder "$CKPT" \
      --steps "$STEPS" --set train_transformer.snapshot_every=$((STEPS / 2)) \
      "${args[@]}" -q
  fi
  nice -n 10 $PY - "$dir" "$OUT/dataset" <<'PYEOF'
import sys
from pathlib import Path
from housewire_model.heldout import heldout_loss
run, data = Path(sys.argv[1]), Path(sys.argv[2])
points = sorted(run.glob("transformer/snapshots/step-*.pt")) + [run / "transformer" / "last.pt"]
with open(run / "heldout.tsv", "w") as f:
    f.write("checkpoint\tloss\taccuracy\n")
    for ck in points:
        h = heldout_loss(ck, data, "test", n=128)
        f.write("%s\t%.4f\t%.2f\n" % (ck.name, h.loss, 100 * h.accuracy))
PYEOF
  [ -f "$dir/samples/manifest.json" ] || nice -n 10 $HW sample --checkpoint "$dir" -n "$N" --seed 0 -o "$dir/samples" -q
  nice -n 10 $PY benchmarks/faults.py "$dir/samples" --json "$dir/faults.json" > "$dir/faults.txt"
  nice -n 10 $HW bench "$dir/samples" --reference "$OUT/dataset" --split test --points 2048 --metrics cd,cvp,kld \
    --json "$dir/bench.json" > "$dir/bench.txt"
}

picked=()
for row in "${ROWS[@]}"; do
  name=${row%%|*}
  if [ -z "$ONLY" ] || [[ " $ONLY " == *" $name "* ]]; then picked+=("$row"); fi
done
i=0
for row in "${picked[@]}"; do
  IFS='|' read -r name sets <<<"$row"
  run_row "$name" "$sets" > "$OUT/$name.log" 2>&1 &
  i=$((i + 1))
  if (( i % 2 == 0 )); then wait; fi
done
wait
for row in "${picked[@]}"; do
  name=${row%%|*}
  echo "== $name"; cat "$OUT/$name/heldout.tsv" "$OUT/$name/faults.txt" "$OUT/$name/bench.txt"
done
