#!/bin/bash
# Provenance end to end (issue 39):
#   1. a training's sidecar records its command line, source commit, seed, and the sha256 of
#      its warm start and teacher; a resumed run keeps the provenance of the run's start;
#   2. `uavarena info` prints it (text and --json), with the weights' checksums, and refuses
#      bad input with exit 2 naming the file;
#   3. `eval --json` records each policy file's path and sha256 (provenance.policies);
#   4. scripts/commit_model.sh copies a checkpoint to a new version byte for byte, records
#      the validation seed and choice rule, points the short name at it, updates the index,
#      and never overwrites a version.
#   bash tests/cli/provenance.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: provenance.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: provenance.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=provenance
source "$(dirname "$0")/../lib/common.bash"
cd "$SRC"

TINY=(--train.total_steps=600 --train.checkpoint_every=300 --train.eval_every=300
      --train.eval_episodes=2 --train.hidden=16 --d3qn.learning_starts=100 --d3qn.batch_size=8
      --train.iot_counts=3 --iot.count=3)
# json FILE EXPR: prints the Python expression EXPR of the JSON object j in FILE.
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }

# --- 1. Recorded at save time. ---
"$BIN" train --out "$T/a" "${TINY[@]}" --seed 5 --train.demo_policy=greedy \
  --d3qn.expert_weight=1 >"$T/a.log" 2>&1 || fail "tiny training failed: $(tail -5 "$T/a.log")"
sc=$T/a/policy.json
[[ $(json "$sc" 'j["provenance"]["training_seed"]') == 5 ]] || fail "training_seed not recorded: $(json "$sc" 'j.get("provenance")')"
[[ $(json "$sc" 'j["provenance"]["command_line"]') == *"train --out $T/a"*"--seed 5"* ]] ||
  fail "command_line not recorded: $(json "$sc" 'j["provenance"]["command_line"]')"
[[ $(json "$sc" 'j["provenance"]["teacher"]') == "{'scripted': 'greedy'}" ]] || fail "teacher: $(json "$sc" 'j["provenance"]["teacher"]')"
[[ $(json "$sc" 'j["provenance"]["warm_start"]') == None ]] || fail "a run from scratch has a warm start"
commit=$(json "$sc" 'j["provenance"]["source_commit"]')
"$BIN" eval --collector greedy --episodes 2 --iot.count=3 --json >"$T/e.json" || fail "eval failed"
[[ $(json "$T/e.json" 'j["provenance"]["binary"]') == *"source commit $commit" ]] ||
  fail "the sidecar's source_commit '$commit' is not the binary's: $(json "$T/e.json" 'j["provenance"]["binary"]')"
# A warm start and a checkpoint teacher are recorded with the sha256 of their weights.
"$BIN" train --out "$T/b" "${TINY[@]}" --seed 6 --train.init="$T/a/policy.pt" \
  --train.demo_policy="$T/a/policy.pt" --d3qn.expert_weight=1 >"$T/b.log" 2>&1 ||
  fail "warm-started training failed: $(tail -5 "$T/b.log")"
sha_a=$(sha256sum "$T/a/policy.pt" | cut -d' ' -f1)
[[ $(json "$T/b/policy.json" 'j["provenance"]["warm_start"]["sha256"]') == "$sha_a" ]] ||
  fail "warm start checksum: $(json "$T/b/policy.json" 'j["provenance"]["warm_start"]')"
[[ $(json "$T/b/policy.json" 'j["provenance"]["teacher"]["sha256"]') == "$sha_a" ]] ||
  fail "teacher checksum: $(json "$T/b/policy.json" 'j["provenance"]["teacher"]')"
# Resumed: the provenance stays the start's (the command with --seed 5, not the --resume one).
"$BIN" train --resume --out "$T/a" --train.total_steps=900 >"$T/r.log" 2>&1 || fail "resume failed: $(tail -5 "$T/r.log")"
[[ $(json "$sc" 'j["env_steps"]') -ge 900 ]] || fail "the resumed run wrote no new checkpoint"
[[ $(json "$sc" 'j["provenance"]["command_line"]') == *"--seed 5"* ]] ||
  fail "the resumed run replaced the start's provenance: $(json "$sc" 'j["provenance"]')"

# --- 2. uavarena info. ---
run info_a info "$T/a"
for want in "role:           collector" "sha256 $(sha256sum "$T/a/policy.pt" | cut -d' ' -f1)" \
    "training_seed: 5" "teacher: greedy (scripted)" "source_commit: $commit" "layout:"; do
  grep -qF "$want" "$T/info_a.out" || fail "info does not print '$want': $(cat "$T/info_a.out")"
done
run info_json info "$T/a/policy.pt" --json
[[ $(json "$T/info_json.out" 'j["weights"]["sha256"]') == "$(sha256sum "$T/a/policy.pt" | cut -d' ' -f1)" ]] ||
  fail "info --json: weights.sha256"
[[ $(json "$T/info_json.out" 'j["provenance"]["training_seed"]') == 5 ]] || fail "info --json: provenance"
# A committed short name: the version it points to, and the provenance recorded after the fact.
run info_jammer info models/jammer.pt --json
[[ $(json "$T/info_jammer.out" 'j["weights"]["symlink_to"]') == jammer_v9.pt ]] || fail "info: models/jammer.pt is not shown as jammer_v9.pt"
[[ $(json "$T/info_jammer.out" 'j["provenance"]["recorded_after_the_fact"]') == True ]] || fail "info: jammer_v9 has no recorded_after_the_fact provenance"
# Bad input: exit 2 and a message naming the problem.
expect2() {  # NAME PATTERN ARGS...
  local name=$1 pattern=$2
  shift 2
  "$BIN" "$@" >"$T/$name.out" 2>"$T/$name.err"
  local code=$?
  [[ $code == 2 ]] || fail "$name: 'uavarena $*' exited $code, not 2: $(cat "$T/$name.err")"
  grep -qE "$pattern" "$T/$name.err" || fail "$name: the message does not name '$pattern': $(cat "$T/$name.err")"
}
expect2 info-none "missing MODEL" info
expect2 info-missing "$T/nothing.json" info "$T/nothing.pt"
expect2 info-scripted "scripted" info greedy
mkdir -p "$T/bad" && cp "$T/a/policy.pt" "$T/a/policy.json" "$T/bad/"
printf 'x' | dd of="$T/bad/policy.pt" bs=1 seek=200 conv=notrunc 2>/dev/null
expect2 info-corrupt "checksum mismatch" info "$T/bad"
echo '{"format": "something else"}' >"$T/bad/policy.json"
expect2 info-foreign "not a D3QN checkpoint sidecar" info "$T/bad/policy.pt"

# --- 3. eval --json names its files. ---
run eval_files eval --collector "$T/a/policy.pt,greedy" --iot.count=3 --episodes 4 --json
python3 - "$T/eval_files.out" "$T/a/policy.pt" "$(sha256sum "$T/a/policy.pt" | cut -d' ' -f1)" <<'PY' || fail "eval --json provenance.policies: $(cat "$T/eval_files.out")"
import json, sys
p = json.load(open(sys.argv[1]))["provenance"]["policies"]
assert p[0] == {"path": sys.argv[2], "sha256": sys.argv[3], "role": "collector", "weight": 1.0}, p[0]
assert p[1] == {"scripted": "greedy", "role": "collector", "weight": 1.0}, p[1]
assert len(p) == 2, p  # no jammer in the single scenario
PY

# --- 4. scripts/commit_model.sh. ---
M=$T/models && mkdir -p "$M"
cm() { bash scripts/commit_model.sh "$@" --models "$M" --uavarena "$BIN"; }
cm "$T/a" test_collector --validation-seed 2000 --choice-rule "the last checkpoint" \
  --validation-episodes 300 >"$T/cm1.out" 2>&1 || fail "commit_model failed: $(cat "$T/cm1.out")"
cmp -s "$T/a/policy.pt" "$M/test_collector_v1.pt" || fail "the committed version's weights differ from the checkpoint's"
[[ $(readlink "$M/test_collector.pt") == test_collector_v1.pt && $(readlink "$M/test_collector.json") == test_collector_v1.json ]] ||
  fail "the short name does not point to v1"
[[ $(json "$M/test_collector_v1.json" 'j["provenance"]["validation"]') == "{'seed': 2000, 'episodes': '300', 'choice_rule': 'the last checkpoint'}" ]] ||
  fail "validation not recorded: $(json "$M/test_collector_v1.json" 'j["provenance"]')"
[[ $(json "$M/test_collector_v1.json" 'j["provenance"]["training_seed"]') == 5 ]] || fail "commit_model lost the training provenance"
run info_committed info "$M/test_collector.pt"
grep -q "choice_rule: the last checkpoint" "$T/info_committed.out" || fail "info does not show the choice rule: $(cat "$T/info_committed.out")"
cm "$T/b" test_collector --validation-seed 2000 --choice-rule "the warm-started one" >"$T/cm2.out" 2>&1 ||
  fail "second commit_model failed: $(cat "$T/cm2.out")"
[[ $(readlink "$M/test_collector.pt") == test_collector_v2.pt ]] || fail "the short name does not point to v2"
cmp -s "$T/a/policy.pt" "$M/test_collector_v1.pt" || fail "committing v2 changed v1"
[[ $(json "$M/index.json" '[h["version"] for h in j["short_names"]["test_collector"]["history"]]') == "['test_collector_v1', 'test_collector_v2']" ]] ||
  fail "index history: $(cat "$M/index.json")"
python3 scripts/model_index.py check "$M" >/dev/null || fail "the index does not match the committed files"
cm "$T/b" test_collector --validation-seed 2000 --choice-rule x --version 1 >"$T/cm3.out" 2>&1 &&
  fail "commit_model overwrote an existing version"
grep -q "never overwritten" "$T/cm3.out" || fail "commit_model --version 1: $(cat "$T/cm3.out")"
cm "$T/b" test_collector --validation-seed 2000 >"$T/cm4.out" 2>&1 && fail "commit_model without a choice rule succeeded"
cm "$T/bad" other --validation-seed 2000 --choice-rule x >"$T/cm5.out" 2>&1 && fail "commit_model accepted a corrupt checkpoint"
[[ ! -e $M/other_v1.pt ]] || fail "commit_model wrote a corrupt checkpoint"
# A swapped version is caught by the index check.
cp "$M/test_collector_v2.pt" "$M/test_collector_v1.pt"
python3 scripts/model_index.py check "$M" >"$T/idx.out" 2>&1 && fail "the index check passed with a swapped version"
grep -q "test_collector_v1.pt: sha256" "$T/idx.out" || fail "the index check does not name the swapped file: $(cat "$T/idx.out")"
exit 0
