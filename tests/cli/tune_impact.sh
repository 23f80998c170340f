#!/bin/bash
# tune and impact end to end: bad tuning input exits 2 naming the key; a tiny search logs
# every evaluation and writes best.ini that --config accepts; --resume re-uses the logged
# evaluations instead of training again; impact prints one row per collector x jammer.
#   bash tests/cli/tune_impact.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: tune_impact.sh UAVARENA_BINARY SOURCE_DIR}
T=$(mktemp -d "${TMPDIR:-/tmp}/uavarena_tune_impact.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

TINY=(--world.size_m=300 --world.deadline_s=60 --world.departure_size_m=50
      --world.landing_size_m=50 --traffic.count=1 --iot.count=2 --iot.edge_margin_m=20
      --train.worlds=4 --train.hidden=16 --d3qn.learning_starts=100 --d3qn.batch_size=16
      --d3qn.replay_capacity=2000 --tune.train_seeds=1 --tune.budget_steps=400
      --tune.eval_episodes=4 --seed 3)

# Bad input: exit 2, message names the key, nothing written.
"$BIN" tune "${TINY[@]}" --tune.params="reward.nope:0:1:0.5" --out "$T/bad" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "unknown key in tune.params: exit code not 2"
grep -q "reward.nope" "$T/e" || fail "unknown key in tune.params: message does not name it: $(cat "$T/e")"
"$BIN" tune "${TINY[@]}" --tune.params="reward.data:5:1:3" --out "$T/bad" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "lower > upper: exit code not 2"
grep -q "tune.params" "$T/e" || fail "lower > upper: message does not name tune.params"
[ ! -e "$T/bad/evals.csv" ] || fail "bad input left an evals.csv behind"

# A search of 3 evaluations.
P=(--tune.params="reward.data:1:20:10" --tune.max_evals=3)
"$BIN" tune "${TINY[@]}" "${P[@]}" --out "$T/run" >"$T/o" 2>"$T/e" || fail "tune failed: $(tail -c 800 "$T/e")"
[ "$(wc -l <"$T/run/evals.csv")" -eq 4 ] || fail "evals.csv should hold a header and 3 evaluations: $(cat "$T/run/evals.csv")"
grep -q "^\[reward\]" "$T/run/best.ini" || fail "best.ini has no [reward] section"
"$BIN" simulate --config "$T/run/best.ini" --episodes 2 --json >"$T/o" 2>"$T/e" ||
  fail "best.ini is not accepted by --config: $(cat "$T/e")"

# Resume with a larger budget: the first 3 are replayed (identical lines), 2 new ones added.
cp "$T/run/evals.csv" "$T/first.csv"
"$BIN" tune "${TINY[@]}" --tune.params="reward.data:1:20:10" --tune.max_evals=5 --resume --out "$T/run" >"$T/o" 2>"$T/e" ||
  fail "tune --resume failed: $(tail -c 800 "$T/e")"
[ "$(wc -l <"$T/run/evals.csv")" -eq 6 ] || fail "resume should add exactly 2 evaluations: $(cat "$T/run/evals.csv")"
[ "$(head -4 "$T/run/evals.csv")" == "$(cat "$T/first.csv")" ] || fail "resume changed the logged evaluations"

# impact: a header, a separator and 2 x 2 rows.
"$BIN" impact --scenario.name=jammer --collectors "greedy;hover" --jammers "none;chase" --episodes 3 >"$T/impact.md" 2>"$T/e" ||
  fail "impact failed: $(cat "$T/e")"
[ "$(grep -c '^| ' "$T/impact.md")" -eq 5 ] || fail "impact table should have a header and 4 rows: $(cat "$T/impact.md")"
"$BIN" impact --scenario.name=single --collectors greedy >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "impact outside the jammer scenario: exit code not 2"
echo "tune_impact: ok"
