#!/usr/bin/env bash
# Two training arms side by side on one GPU, one resumable chunk each (an A/B; see docs/gpu_workflow.md).
#
#   ARM_A="--set …" ARM_B="--set …" bash legged_traverse/scripts/ab_chunk.sh TASK SECONDS new|resume [train.py args...]
#
# Each arm runs train_chunk.sh in its own process with its own logs (/tmp/ab_a, /tmp/ab_b), the shared train.py args
# and its own ARM_x args. "resume" continues each arm from its newest chunk on this machine. $OUT/a and $OUT/b each
# receive the checkpoint parts and one meta.tgz (configs, events, train.log, eval.json): $OUT returns at most 8 files.
set -uo pipefail
task=$1; secs=$2; mode=$3; shift 3
export PYTHONUNBUFFERED=1
out_root=${OUT:-chunk_out}
from() { if [ "$mode" = new ]; then echo none; else ls -td /tmp/ab_"$1"/"$task"/20*_chunk | head -1; fi; }
for x in a b; do
  rm -rf "/tmp/ab_out_$x" && mkdir -p "$out_root/$x"
  arm_var="ARM_${x^^}"
  # shellcheck disable=SC2086  # ARM_x holds several words on purpose
  (OUT="/tmp/ab_out_$x" LOGS_ROOT="/tmp/ab_$x" bash legged_traverse/scripts/train_chunk.sh "$task" "$(from "$x")" \
    "$secs" "$@" ${!arm_var:-} > "/tmp/ab_out_$x.txt" 2>&1) &
done
wait
for x in a b; do
  mv /tmp/ab_out_"$x"/*.part_* "$out_root/$x/" 2>/dev/null
  tar czf "$out_root/$x/meta.tgz" -C "/tmp/ab_out_$x" .
  arm_var="ARM_${x^^}"; echo "=== arm $x: ${!arm_var:-}"; cat "/tmp/ab_out_$x.txt"
done
