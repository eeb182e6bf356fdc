#!/usr/bin/env bash
# Two training arms side by side on one GPU, one resumable chunk each (an A/B; see docs/guides/gpu_workflow.md).
#
#   ARM_A="--set …" ARM_B="--set …" bash tools/ab_chunk.sh TASK SECONDS new|resume [train.py args...]
#
# Each arm runs train_chunk.sh in its own process with its own logs ($AB_ROOT/ab_a, $AB_ROOT/ab_b; AB_ROOT defaults to
# /tmp), the shared train.py args and its own ARM_x args. "resume" continues each arm from its newest chunk there;
# "new" starts both from scratch, or both from the checkpoint folder AB_FROM (e.g. a shipped policy) when it is set.
# $OUT/a and $OUT/b each receive the checkpoint parts and one meta.tgz (configs, events, train.log, eval.json): a
# lent machine's $OUT returns at most 8 files.
set -uo pipefail
if [ $# -lt 3 ] || { [ "$3" != new ] && [ "$3" != resume ]; }; then
  echo "usage: [ARM_A=…] [ARM_B=…] bash tools/ab_chunk.sh TASK SECONDS new|resume [train.py args...]" >&2
  exit 2
fi
task=$1; secs=$2; mode=$3; shift 3
export PYTHONUNBUFFERED=1
out_root=${OUT:-chunk_out}
root=${AB_ROOT:-/tmp}
from() { if [ "$mode" = new ]; then echo "${AB_FROM:-none}"; else ls -td "$root/ab_$1/$task"/20*_chunk | head -1; fi; }
pids=()
for x in a b; do
  rm -rf "$root/ab_out_$x" && mkdir -p "$root" "$out_root/$x"
  arm_var="ARM_${x^^}"
  # shellcheck disable=SC2086  # ARM_x holds several words on purpose
  (OUT="$root/ab_out_$x" LOGS_ROOT="$root/ab_$x" bash "$(dirname "$0")/train_chunk.sh" "$task" "$(from "$x")" \
    "$secs" "$@" ${!arm_var:-} > "$root/ab_out_$x.txt" 2>&1) &
  pids+=($!)
done
rc=0
for pid in "${pids[@]}"; do wait "$pid" || rc=1; done
for x in a b; do
  mv "$root/ab_out_$x"/*.part_* "$out_root/$x/" 2>/dev/null
  [ -d "$root/ab_out_$x" ] && tar czf "$out_root/$x/meta.tgz" -C "$root/ab_out_$x" .
  arm_var="ARM_${x^^}"; echo "=== arm $x: ${!arm_var:-}"; cat "$root/ab_out_$x.txt"
done
exit $rc
