#!/usr/bin/env bash
# One resumable chunk of training, for lent or pre-emptible GPU machines (see docs/guides/gpu_workflow.md):
#
#   bash tools/train_chunk.sh TASK FROM SECONDS [train.py args...]
#
# Output files: model_<it>.pt.part_aa, _ab, ... (join them with cat), env_cfg.json, train_cfg.json, events, train.log.
# FROM is a folder holding a checkpoint (model_<it>.pt, env_cfg.json, train_cfg.json), e.g. a shipped policy in
# resources/policies/, or "none" for a fresh run. The chunk resumes from it, trains for SECONDS of wall clock
# (--time_limit: the run saves the iteration that passes it), and puts the newest checkpoint, its configs, the
# TensorBoard events and the log in $OUT (default ./chunk_out). With EVAL=1 it then prints and saves the success
# rates of the new checkpoint (eval.json).
set -euo pipefail
task=$1; from=$2; secs=$3; shift 3
logs=${LOGS_ROOT:-/tmp/legged_traverse_logs}
out=${OUT:-chunk_out}
mkdir -p "$logs" "$out"
resume=()
if [ "$from" != none ]; then
  resume=(--resume --load_run "$(realpath "$from")")  # train.py says so in one line when FROM has no checkpoint
fi
python train.py --task "$task" --headless --logs_root "$logs" --run_name chunk --time_limit "$secs" \
  "${resume[@]}" "$@" > "$out/train.log" 2>&1 || { tail -20 "$out/train.log"; exit 1; }
run=$(ls -td "$logs"/*/20*_chunk | head -1)
ckpt=$(ls -v "$run"/model_*.pt | tail -1)
cp "$run"/env_cfg.json "$run"/train_cfg.json "$out"/
# A teacher checkpoint with its optimizer state is ~19 MB, over the 16 MiB a returned file may have: send it in
# parts (here: cat model_<it>.pt.part_* > model_<it>.pt).
split -b 15M "$ckpt" "$out/$(basename "$ckpt").part_"
cp "$run"/events.out.tfevents.* "$out"/ 2>/dev/null || true
# what the resume changed or could not carry over (settings that differ from the run's, physics restored, state
# started afresh): in the reply, not only in train.log, so a recipe slip is seen while the machine is still held
grep -E "^note:|the setting this policy was trained with|starting afresh" "$out/train.log" || true
grep -E "Learning iteration|Computation|Iteration time|time limit" "$out/train.log" | tail -4
if [ "${EVAL:-0}" = 1 ]; then
  python -m legged_traverse.scripts.evaluate --task "$task" --load_run "$run" --num_envs "${EVAL_ENVS:-2048}" \
    | tail -1 > "$out/eval.json"
  cat "$out/eval.json"
fi
