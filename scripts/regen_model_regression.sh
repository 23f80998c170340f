#!/usr/bin/env bash
# Rewrites the expected outputs of the model regression test (tests/data/model_regression/
# VERSION.json) from this build, for every case or the VERSIONs given. Run it only when a
# change is meant to move a model's evaluation, and say so in the commit and in
# docs/results.md; `git diff tests/data/model_regression` shows what moved.
# usage: scripts/regen_model_regression.sh [BUILD_DIR/uavarena] [VERSION ...]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/uavarena
if [[ $# -gt 0 && -x $1 && ! -d $1 ]]; then bin=$1; shift; fi
versions=("$@")
if [[ ${#versions[@]} -eq 0 ]]; then
  mapfile -t versions < <(grep -Ev '^(#|$)' tests/data/model_regression/cases.txt | cut -d' ' -f1)
fi
for v in "${versions[@]}"; do
  bash tests/model_regression/check.sh "$bin" . "$v" "tests/data/model_regression/$v.json"
  echo "wrote tests/data/model_regression/$v.json"
done
