#!/bin/bash
# robustness end to end on a tiny jammer world: bad input exits 2 naming the problem and
# writes nothing; a run trains one BR per compared player and seed, snapshots each budget,
# and reports every compared player against the same held-out set (fixed opponents and every
# BR of its role's opponents); --resume trains nothing again and gives the same result; a
# resume with other settings is refused.
#   bash tests/cli/robustness.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: robustness.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=robustness
source "$(dirname "$0")/../lib/common.bash"

TINY=(--world.size_m=300 --world.deadline_s=60 --world.departure_size_m=50
      --world.landing_size_m=50 --traffic.count=1 --iot.count=2 --iot.edge_margin_m=20
      --train.worlds=4 --train.hidden=16 --d3qn.learning_starts=100 --d3qn.batch_size=16
      --d3qn.replay_capacity=2000 --train.checkpoint_every=200 --seed 3)
R=(robustness "${TINY[@]}" --collectors evade,greedy --jammers chase --br-budget 200,400
   --br-seeds 1 --episodes 8)

# Bad input: exit 2, the message names the problem, no --out directory.
bad() {  # bad NAME PATTERN ARGS...
  local name=$1 pattern=$2
  shift 2
  "$BIN" "${R[@]}" "$@" --out "$T/$name" >"$T/$name.out" 2>"$T/$name.err"
  [ $? -eq 2 ] || fail "$name: exit code not 2: $(cat "$T/$name.err")"
  grep -q -- "$pattern" "$T/$name.err" || fail "$name: message does not name '$pattern': $(cat "$T/$name.err")"
  [ ! -e "$T/$name" ] || fail "$name: bad input left $T/$name behind"
}
bad budgets "br-budget" --br-budget 400,200
bad player "no_such" --held-out-jammers no_such.pt
bad teacher "auto" --br-teacher-jammer auto
bad key "train.total_steps" --train.total_steps=5

run first "${R[@]}" --out "$T/run" --json
python3 - "$T/run" "$T/first.out" <<'PY' || fail "result.json: see above"
import json, os, sys
d, out = sys.argv[1], sys.argv[2]
r = json.load(open(os.path.join(d, "result.json")))
assert r["format"] == "uavarena-robustness", r["format"]
assert json.load(open(out))["players"] == r["players"]
jobs = [b["job"] for b in r["best_responses"]]
# One BR per compared player and seed: two jammer BRs, one collector BR.
assert sorted(jobs) == ["collector-vs-jammer1-seed1", "jammer-vs-collector1-seed1",
                        "jammer-vs-collector2-seed1"], jobs
for j in jobs:
    for b in (200, 400):
        assert os.path.exists(os.path.join(d, "br", j, "policy_%d.pt" % b)), (j, b)
players = {p["label"]: p for p in r["players"]}
# Each compared collector faces 3 fixed jammers and both jammer BRs; the jammer 2 collectors
# and the collector BR.
assert players["evade"]["mean"]["opponents"] == 5, players["evade"]["mean"]
assert players["chase"]["mean"]["opponents"] == 3, players["chase"]["mean"]
mine = lambda label: [c for c in r["cells"] if c["player"] == label and c["kind"] != "curve"]
cells = mine("evade")
assert sorted(c["jammer"] for c in cells) == sorted(
    ["chase", "guard", "intercept", "jammer-vs-collector1-seed1", "jammer-vs-collector2-seed1"])
# The worst case is the lowest cell (a collector) and the highest (a jammer).
for label, pick in (("evade", min), ("greedy", min)):
    scores = [c["summary"]["score"] for c in mine(label)]
    assert abs(players[label]["worst"]["score"] - pick(scores)) < 1e-12, label
scores = [c["summary"]["score"] for c in mine("chase")]
assert abs(players["chase"]["worst"]["score"] - max(scores)) < 1e-12
# The curve: the player against its own BR at every budget.
assert [c["budget_steps"] for c in players["evade"]["curve"]] == [200, 400]
assert r["provenance"]["policies"], "no policies in the provenance"
PY
# Resume: nothing is trained again, the result is the same.
cp "$T/run/result.json" "$T/first.json"
run again "${R[@]}" --out "$T/run" --resume
grep -q "training " "$T/again.err" && fail "--resume trained again: $(cat "$T/again.err")"
python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a['players']==b['players'] and a['cells']==b['cells']" \
  "$T/first.json" "$T/run/result.json" || fail "--resume changed the result"
# Without --resume the directory is refused; with other settings too.
"$BIN" "${R[@]}" --out "$T/run" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "a used --out without --resume: exit code not 2"
grep -q -- "--resume" "$T/e" || fail "a used --out: message does not mention --resume: $(cat "$T/e")"
"$BIN" "${R[@]}" --eval-seed 99 --out "$T/run" --resume >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "a resume with other settings: exit code not 2"
grep -q "eval_seed" "$T/e" || fail "a resume with other settings: message does not name eval_seed: $(cat "$T/e")"
echo "robustness: ok"
