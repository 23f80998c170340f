#!/bin/bash
# tune and impact end to end: bad tuning input exits 2 naming the key; a tiny search logs
# every evaluation and writes best.ini that --config accepts; --resume re-uses the logged
# evaluations instead of training again; impact prints one row per collector x jammer.
#   bash tests/cli/tune_impact.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: tune_impact.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=tune_impact
source "$(dirname "$0")/../lib/common.bash"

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
# tune --resume reads its configuration from the run directory (config.ini): only --out and a
# larger budget are given, and the 5 logged evaluations are replayed, 1 more added; a changed
# key is refused naming it.
grep -q "^max_evals = 5" "$T/run/config.ini" || fail "tune did not save its configuration: $(cat "$T/run/config.ini")"
"$BIN" tune --resume --out "$T/run" --tune.max_evals=6 >"$T/o" 2>"$T/e" ||
  fail "tune --resume with only --out failed: $(tail -c 800 "$T/e")"
[ "$(wc -l <"$T/run/evals.csv")" -eq 7 ] || fail "tune --resume with only --out should add 1 evaluation: $(cat "$T/run/evals.csv")"
"$BIN" tune --resume --out "$T/run" --tune.eval_episodes=9 >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "tune --resume with another tune.eval_episodes: exit code not 2"
grep -q "tune.eval_episodes" "$T/e" || fail "tune --resume with another key: the message does not name it: $(cat "$T/e")"

# The tiny world and learner without the tune keys.
J=(--world.size_m=300 --world.deadline_s=60 --world.departure_size_m=50 --world.landing_size_m=50
   --traffic.count=1 --iot.count=2 --iot.edge_margin_m=20 --train.worlds=4 --train.hidden=16
   --d3qn.learning_starts=100 --d3qn.batch_size=16 --d3qn.replay_capacity=2000 --seed 3)

# Several --config files apply in order: the base, then best.ini over it; the command line
# overrides both. The run's config.ini says which values were used.
printf '[reward]\ndata = 3\ncollision = 7\n' >"$T/base.ini"
printf '[reward]\ndata = 11\n' >"$T/best.ini"
"$BIN" train "${J[@]}" --config "$T/base.ini" --config "$T/best.ini" --train.total_steps=200 \
  --train.checkpoint_every=200 --train.eval_every=200 --train.eval_episodes=2 --out "$T/combined" >"$T/o" 2>"$T/e" ||
  fail "train with two --config files failed: $(tail -c 800 "$T/e")"
grep -A30 '^\[reward\]' "$T/combined/config.ini" | grep -q '^data = 11$' || fail "the later --config did not override: $(cat "$T/combined/config.ini")"
grep -A30 '^\[reward\]' "$T/combined/config.ini" | grep -q '^collision = 7$' || fail "the earlier --config was lost: $(cat "$T/combined/config.ini")"

# The jammer's weights: its objective is 1 minus the collector's mission score against the
# fixed opponent, on the validation episodes; the kept policy reproduces it with eval.
"$BIN" tune "${J[@]}" --scenario.name=jammer --train.role=jammer --tune.opponents=greedy \
  --tune.teacher=chase --tune.params="jammer_reward.score:1:20:10" --tune.max_evals=1 --tune.train_seeds=1 \
  --tune.budget_steps=400 --tune.eval_episodes=6 --tune.eval_seed=77 --out "$T/jam" >"$T/o" 2>"$T/e" ||
  fail "jammer tune failed: $(tail -c 800 "$T/e")"
value=$(awk -F, 'NR == 2 {print $3}' "$T/jam/evals.csv")
"$BIN" eval "${J[@]:0:7}" --scenario.name=jammer --collector greedy --jammer "$T/jam/policies/eval_0_seed0.pt" \
  --episodes 6 --seed 77 --json >"$T/jam.json" 2>"$T/e" || fail "eval of the kept jammer failed: $(cat "$T/e")"
python3 - "$T/jam.json" "$value" <<'PY' || fail "the jammer's objective is not 1 - the collector's score"
import json, sys
score = json.load(open(sys.argv[1]))["score"]
assert abs((1 - score) - float(sys.argv[2])) < 1e-9, (score, sys.argv[2])
PY
"$BIN" tune "${J[@]}" --scenario.name=single --train.role=jammer --tune.params="jammer_reward.score:1:20:10" --out "$T/nojam" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "a jammer tune outside the jammer scenario: exit code not 2"
"$BIN" tune "${J[@]}" --scenario.name=jammer --train.role=jammer --tune.opponents=nobody \
  --tune.params="jammer_reward.score:1:20:10" --out "$T/badopp" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "an unknown opponent: exit code not 2"
grep -q "nobody" "$T/e" || fail "an unknown opponent: message does not name it: $(cat "$T/e")"
[ ! -e "$T/badopp" ] || fail "a bad opponent left a directory behind"

# impact: a header, a separator and 2 x 2 rows.
"$BIN" impact --scenario.name=jammer --collectors greedy,hover --jammers none,chase --episodes 3 >"$T/impact.md" 2>"$T/e" ||
  fail "impact failed: $(cat "$T/e")"
[ "$(grep -c '^| ' "$T/impact.md")" -eq 5 ] || fail "impact table should have a header and 4 rows: $(cat "$T/impact.md")"
"$BIN" impact --scenario.name=single --collectors greedy >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "impact outside the jammer scenario: exit code not 2"
echo "tune_impact: ok"
