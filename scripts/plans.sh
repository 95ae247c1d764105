# Sourced by the training scripts (`. "$(dirname "$0")/plans.sh"`), which set $HW to their hwire.
#
#   plans_dataset N SEED PLANS DATASET [build-dataset options...]
#
# `hwire synth-plans -n N --seed SEED` into PLANS once (PLANS/.done marks it finished), then
# `hwire build-dataset PLANS -o DATASET --seed SEED OPTIONS` (which resumes a build that was killed).
plans_dataset() {
  local n=$1 seed=$2 plans=$3 dataset=$4
  shift 4
  [ -f "$plans/.done" ] || { $HW synth-plans -n "$n" -o "$plans" --seed "$seed" 2>/dev/null && touch "$plans/.done"; }
  $HW build-dataset "$plans" -o "$dataset" --seed "$seed" "$@" 2>/dev/null
}
