#!/usr/bin/env bash
# Keeps a copy of a running training's policy at each periodic evaluation, so a checkpoint
# can be chosen afterwards by its validation score (DIR/eval.csv): the trainer itself keeps
# only the latest. Run it beside `uavarena train --out DIR`; it stops when DIR/summary.json
# appears (the training finished).
# usage: scripts/keep_checkpoints.sh RUN_DIR OUT_DIR   -> OUT_DIR/policy_STEPS.{pt,json}
set -euo pipefail
dir=${1:?usage: keep_checkpoints.sh RUN_DIR OUT_DIR}
out=${2:?usage: keep_checkpoints.sh RUN_DIR OUT_DIR}
mkdir -p "$out"
kept=0
while :; do
  finished=0
  [ -f "$dir/summary.json" ] && finished=1
  if [ -f "$dir/eval.csv" ]; then
    rows=$(($(wc -l <"$dir/eval.csv") - 1))
    if [ "$rows" -gt "$kept" ]; then
      # The evaluation row is written right after the checkpoint of the same step.
      sleep 2
      steps=$(tail -1 "$dir/eval.csv" | cut -d, -f1)
      cp "$dir/policy.pt" "$out/policy_$steps.pt.tmp" && mv "$out/policy_$steps.pt.tmp" "$out/policy_$steps.pt"
      cp "$dir/policy.json" "$out/policy_$steps.json.tmp" && mv "$out/policy_$steps.json.tmp" "$out/policy_$steps.json"
      kept=$rows
    fi
  fi
  [ "$finished" -eq 1 ] && break
  sleep 5
done
