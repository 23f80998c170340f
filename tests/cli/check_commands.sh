#!/bin/bash
# scripts/check_commands.sh (issue 39): it passes on the tree, and it fails, naming the file,
# when a model file that a results command names is swapped for another, or when a short name
# is pointed at another version than models/index.json says.
#   bash tests/cli/check_commands.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: check_commands.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: check_commands.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=check_commands
source "$(dirname "$0")/../lib/common.bash"

bash "$SRC/scripts/check_commands.sh" "$SRC" >"$T/ok.out" 2>&1 || fail "check_commands fails on the tree: $(cat "$T/ok.out")"
grep -qE "check_commands: [1-9][0-9]* model files in commands checked" "$T/ok.out" ||
  fail "check_commands checked no command: $(cat "$T/ok.out")"

# A copy of what the script reads, in which one model file is then swapped.
copy() {
  rm -rf "$T/repo" && mkdir -p "$T/repo/docs" "$T/repo/results" "$T/repo/scripts"
  cp -a "$SRC/models" "$T/repo/"
  cp "$SRC/docs/results.md" "$T/repo/docs/"
  cp "$SRC/scripts/check_commands.sh" "$SRC/scripts/model_index.py" "$T/repo/scripts/"
  for d in "$SRC"/results/*/; do
    d=$(basename "$d")
    mkdir -p "$T/repo/results/$d"
    cp "$SRC/results/$d"/*.json "$SRC/results/$d"/README.md "$T/repo/results/$d/" 2>/dev/null || true
  done
}
copy
bash "$T/repo/scripts/check_commands.sh" "$T/repo" >"$T/copy.out" 2>&1 || fail "check_commands fails on the unchanged copy: $(cat "$T/copy.out")"
# The same bytes under the same name, from a model of the same size: only the checksum tells.
cp "$SRC/models/collector_single_v4.pt" "$T/repo/models/collector_single_v5.pt"
bash "$T/repo/scripts/check_commands.sh" "$T/repo" >"$T/swap.out" 2>&1 && fail "check_commands passed with a swapped model file"
grep -q "models/collector_single_v5.pt has sha256" "$T/swap.out" || fail "the failure does not name the swapped file: $(cat "$T/swap.out")"
grep -q "model index: models/collector_single_v5.pt: sha256" "$T/swap.out" || fail "the index check does not name the swapped file: $(cat "$T/swap.out")"
# A short name pointed at another version.
copy
ln -sfn collector_single_v4.pt "$T/repo/models/collector_single.pt"
bash "$T/repo/scripts/check_commands.sh" "$T/repo" >"$T/link.out" 2>&1 && fail "check_commands passed with a short name pointing elsewhere"
grep -q "models/collector_single.pt: points to collector_single_v4.pt" "$T/link.out" || fail "the failure does not name the short name: $(cat "$T/link.out")"
exit 0
