# Sourced by the scripts that compare transformer rows trained on one frozen autoencoder (size_sweep.sh,
# vertex_head_ablation.sh, causal_decoder_ablation.sh) after they set OUT: the tools, one thread each, the plans
# helper, and
#
#   train_row DIR DATA STEPS SNAP [KEY=VALUE ...]
#       the small preset's transformer from scratch on $CKPT's autoencoder, STEPS steps in one schedule, a
#       snapshot every SNAP, the settings given (--set); a killed row goes on, a finished one trains nothing
#   heldout_table DIR DATA
#       DIR/table.tsv (step, seconds, loss, accuracy): each snapshot's and last.pt's teacher-forced loss on
#       the first 128 houses of DATA's test split, with the training seconds the log has at (or nearest) it
#   two_at_a_time FUNC ROW ...
#       FUNC ROW for each row, in the background, two at a time, into $OUT/NAME.log (NAME: ROW up to its "|")
#   ablation_rows ROW ...
#       each ROW ("NAME|KEY=VALUE ...") whose NAME is in $ONLY (every one if it is empty), two at a time: train_row
#       into $OUT/NAME on $OUT/dataset for $STEPS steps (a snapshot at half), heldout_table, $N samples at seed 0,
#       benchmarks/faults.py and the bench against the test split at 2048 points; then each row's tables
HW=${HW:-.venv/bin/hwire}
PY=${PY:-.venv/bin/python}
CKPT=${CKPT:-checkpoints/synthetic-small.pt}
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
mkdir -p "$OUT"
. "$(dirname "${BASH_SOURCE[0]}")/plans.sh"

train_row() {
  local dir=$1 data=$2 steps=$3 snap=$4 args=()
  shift 4
  for s in "$@"; do args+=(--set "$s"); done
  if [ -f "$dir/transformer/last.pt" ]; then  # the run's own checkpoint carries the autoencoder it trains on
    nice -n 10 $HW train transformer --data "$data" -o "$dir" --steps "$steps" --resume -q
  else
    nice -n 10 $HW train transformer --data "$data" -o "$dir" --config small --autoencoder "$CKPT" \
      --steps "$steps" --set train_transformer.snapshot_every="$snap" "${args[@]}" -q
  fi
}

heldout_table() {
  nice -n 10 $PY - "$1" "$2" <<'PYEOF'
import csv, sys
from pathlib import Path
from housewire_model.checkpoint import load_checkpoint
from housewire_model.heldout import heldout_loss
run, data = Path(sys.argv[1]), Path(sys.argv[2])
seconds = {}
with open(run / "transformer" / "log.csv", newline="") as f:
    for r in csv.DictReader(f):
        if r.get("seconds"):
            seconds[int(r["step"])] = float(r["seconds"])
snapshots = {int(p.stem.split("-")[1]): p for p in run.glob("transformer/snapshots/step-*.pt")}
last = run / "transformer" / "last.pt"
points = dict(snapshots)
points.setdefault(int(load_checkpoint(last)["step"]), last)  # last.pt, unless a snapshot is the same step
rows = []
for step, ck in sorted(points.items()):
    h = heldout_loss(ck, data, "test", n=128)
    sec = seconds[min(seconds, key=lambda s: abs(s - step))]  # its own row, else the nearest logged
    rows.append((step, sec, h.loss, 100 * h.accuracy))
with open(run / "table.tsv", "w") as f:
    f.write("step\tseconds\tloss\taccuracy\n")
    for r in sorted(set(rows)):
        f.write("%d\t%.0f\t%.4f\t%.2f\n" % r)
PYEOF
}

two_at_a_time() {
  local func=$1 i=0
  shift
  for row in "$@"; do
    "$func" "$row" > "$OUT/${row%%|*}.log" 2>&1 &
    i=$((i + 1))
    if (( i % 2 == 0 )); then wait; fi
  done
  wait
}

ablation_row() {
  local name sets dir
  IFS='|' read -r name sets <<<"$1"
  dir="$OUT/$name"
  # shellcheck disable=SC2086  # the settings, one word each
  train_row "$dir" "$OUT/dataset" "$STEPS" $((STEPS / 2)) $sets
  heldout_table "$dir" "$OUT/dataset"
  [ -f "$dir/samples/manifest.json" ] || nice -n 10 $HW sample --checkpoint "$dir" -n "$N" --seed 0 -o "$dir/samples" -q
  nice -n 10 $PY benchmarks/faults.py "$dir/samples" --json "$dir/faults.json" > "$dir/faults.txt"
  nice -n 10 $HW bench "$dir/samples" --reference "$OUT/dataset" --split test --points 2048 --metrics cd,cvp,kld \
    --json "$dir/bench.json" > "$dir/bench.txt"
}

ablation_rows() {
  local row name picked=()
  for row in "$@"; do
    if [ -z "${ONLY:-}" ] || [[ " $ONLY " == *" ${row%%|*} "* ]]; then picked+=("$row"); fi
  done
  two_at_a_time ablation_row "${picked[@]}"
  for row in "${picked[@]}"; do
    name=${row%%|*}
    echo "== $name"; cat "$OUT/$name/table.tsv" "$OUT/$name/faults.txt" "$OUT/$name/bench.txt"
  done
}
