#!/bin/bash
# What a new user meets on day one (issue 42): progress lines that end on the final count,
# suggestions for misspelt policies and keys, normalised mixture weights, eval's text that says
# what its intervals and figures are, h2h's table, Ctrl-C during eval, rule errors with their
# values, config value errors with file and line, --help with the preset's defaults,
# trajectory's outcome, and a checkpoint's action set refused in a scenario that flies another.
#   bash tests/cli/day_one.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: day_one.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: day_one.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=day_one
source "$(dirname "$0")/../lib/common.bash"
cd "$SRC" || fail "no source directory $SRC"
SMALL=(--world.size_m=400 --world.deadline_s=80 --iot.count=3 --traffic.count=1)

# expect_usage_error NAME PATTERN ARGS...: exit code 2 and PATTERN in the message.
expect_usage_error() {
  local name=$1 pattern=$2
  shift 2
  "$BIN" "$@" >"$T/$name.out" 2>"$T/$name.err"
  local code=$?
  [ $code -eq 2 ] || fail "$name: exit code $code, not 2: $(cat "$T/$name.err")"
  grep -q -- "$pattern" "$T/$name.err" || fail "$name: no '$pattern' in: $(cat "$T/$name.err")"
}

# 1. Progress ends on the final count (stderr is not a terminal here: plain lines).
run progress eval --collector greedy "${SMALL[@]}" --episodes 40
tail -1 "$T/progress.err" | grep -q "eval: 40/40 episodes" ||
  fail "eval's progress does not end on 40/40: $(cat "$T/progress.err")"

# 2. Misspelt policies, options and INI keys get the nearest name.
expect_usage_error policy_typo "did you mean 'chase'" eval --collector greedy --jammer chsae "${SMALL[@]}" --episodes 2
expect_usage_error option_typo "did you mean 'iot.count'" eval --collector greedy --iot.cuont=3 --episodes 2
printf '[iot]\ncuont = 3\n' >"$T/typo.ini"
expect_usage_error ini_typo "line 2: unknown config key 'iot.cuont' (did you mean 'iot.count'?)" \
  eval --collector greedy --config "$T/typo.ini" --episodes 2

# 4. Mixture weights are echoed normalised; 6. eval's text says what it shows.
run text eval --collector greedy --jammer chase:1,guard:2 "${SMALL[@]}" --episodes 20 --seed 5
grep -q "jammer chase:0.3333,guard:0.6667" "$T/text.out" || fail "weights not normalised: $(cat "$T/text.out")"
grep -q "seed 5" "$T/text.out" || fail "eval's text does not give the seed"
grep -q "95% intervals (Wilson for rates, percentile bootstrap for means)" "$T/text.out" ||
  fail "eval's text does not say what its intervals are: $(cat "$T/text.out")"
grep -q "^score .*mission score: DR of a successful mission, else 0" "$T/text.out" || fail "score is not explained"
grep -q "^jammer collided [0-9.]*  \[" "$T/text.out" || fail "jammer collisions without an interval"
run nojam eval --collector greedy --jammer none "${SMALL[@]}" --episodes 10
grep -q "jammer collided" "$T/nojam.out" && fail "jammer collisions printed without a jammer"

# 7. h2h prints an aligned table with eval's intervals; --csv the CSV.
run h2h h2h --collectors greedy,hover --jammers none,chase "${SMALL[@]}" --episodes 20 --seed 3
grep -q "^collector  none  *chase" "$T/h2h.out" || fail "h2h's table has no header row: $(cat "$T/h2h.out")"
grep -qE "^greedy  +[0-9.]+ \[[0-9.]+, [0-9.]+\]" "$T/h2h.out" || fail "h2h's cells lack intervals: $(cat "$T/h2h.out")"
run h2h_csv h2h --collectors greedy,hover --jammers none,chase "${SMALL[@]}" --episodes 20 --seed 3 --csv
head -1 "$T/h2h_csv.out" | grep -q "^collector,none,chase,se:none,se:chase$" || fail "h2h --csv header: $(head -1 "$T/h2h_csv.out")"
run h2h_json h2h --collectors greedy --jammers chase "${SMALL[@]}" --episodes 20 --seed 3 --json
run eval_same eval --collector greedy --jammer chase "${SMALL[@]}" --episodes 20 --seed 3 --json
python3 - "$T/h2h_json.out" <<'PY' || fail "h2h --json: no interval around its mean"
import json, sys
j = json.load(open(sys.argv[1]))
lo, hi = j["ci"][0][0]
assert lo <= j["mean"][0][0] <= hi, j
PY

# 8. Ctrl-C during eval: a partial result over the first episodes, exit 130.
UAVARENA_TEST_SIGNAL=INT:30 "$BIN" eval --collector greedy "${SMALL[@]}" --episodes 400 --json \
  --episodes-csv "$T/partial.csv" >"$T/int.out" 2>"$T/int.err"
code=$?
[ $code -eq 130 ] || fail "eval stopped by SIGINT: exit code $code, not 130: $(cat "$T/int.err")"
grep -q "stopped by SIGINT; the result below is over episodes 0\.\." "$T/int.err" || fail "no partial note: $(cat "$T/int.err")"
python3 - "$T/int.out" <<'PY' || fail "the partial JSON is not marked or not a prefix: $(cat "$T/int.out")"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["interrupted"] == "SIGINT" and 0 < j["episodes"] < 400, j
PY
[ -e "$T/partial.csv" ] && fail "a partial evaluation wrote --episodes-csv"

# 9. A rule between keys gives both values; 12. a bad value in a file names the file and line.
expect_usage_error rule "train.checkpoint_every = 300" train --out "$T/r" --train.total_steps=1000 \
  --train.checkpoint_every=300 --train.eval_every=500
[ -e "$T/r" ] && fail "a refused train left its directory"
printf '[iot]\ncount = twenty\n' >"$T/bad.ini"
expect_usage_error value_line "bad.ini: line 2: config key 'iot.count': not an integer" \
  eval --collector greedy --config "$T/bad.ini" --episodes 2

# 10. --help: the preset's defaults, `help COMMAND`, (default X).
# help_of KEY ARGS...: the help text of option --KEY in `uavarena ARGS... --help`, on one line.
help_of() {
  local key=$1
  shift
  "$BIN" "$@" --help | tr -s ' \n' '  ' | sed 's/ --/\n--/g' | grep "^--$key "
}
help_of jammer_reward.mode eval | grep -q "(default paper)" ||
  fail "eval --help: the single preset's jammer reward is not shown: $(help_of jammer_reward.mode eval)"
help_of jammer_reward.mode eval --scenario.name=jammer | grep -q "(default game)" ||
  fail "--scenario.name=jammer --help does not show the jammer preset's defaults"
help_of obs.action_mask eval --jammer chase | grep -q "(default traffic)" ||
  fail "eval --jammer chase --help does not show the jammer preset's flags: $(help_of obs.action_mask eval --jammer chase)"
"$BIN" help eval | grep -q "^usage: uavarena eval" || fail "uavarena help eval is not eval's help"
"$BIN" trajectory --help | grep -q "(=greedy)" && fail "trajectory --help writes (=greedy)"

# 13. trajectory prints the episode's outcome.
run traj trajectory --collector greedy "${SMALL[@]}" --out "$T/traj/ep"
grep -qE "^episode 0 of evaluation seed 1: (success|collision|obstacle|missed).* mission score [0-9.]+" "$T/traj.out" ||
  fail "trajectory does not print the outcome: $(cat "$T/traj.out")"

# A checkpoint's action set is refused where the scenario flies another of the same size:
# v5 as if trained at 15 m/s (its sidecar edited; the weights' checksum still holds).
python3 - "$SRC/models/collector_single.json" "$T/slow.json" <<'PY' || fail "cannot write the edited sidecar"
import json, sys
j = json.load(open(sys.argv[1]))
head, tail = j["scenario_ini"].split("[collector]", 1)
j["scenario_ini"] = head + "[collector]" + tail.replace("max_speed_mps = 20", "max_speed_mps = 15", 1)
json.dump(j, open(sys.argv[2], "w"))
PY
cp "$SRC/models/collector_single.pt" "$T/slow.pt"
expect_usage_error action_set "trained with collector.max_speed_mps = 15 and fixes it (its action set); this scenario has collector.max_speed_mps = 20" \
  eval --collector "$T/slow.pt" --episodes 2
run action_set_ok eval --collector "$T/slow.pt" --collector.max_speed_mps=15 "${SMALL[@]}" --episodes 2
# The planner as a teacher needs its labels taken when the rows are collected: a usage error.
expect_usage_error planner_teacher "config key 'train.demo_policy': rollout plans in copies" \
  train --out "$T/planner_teacher" --scenario.name=jammer --train.demo_policy=rollout \
  --d3qn.expert_weight=1 --train.total_steps=100
[ -e "$T/planner_teacher" ] && fail "a refused train left its directory"
echo "day_one: all checks passed"
