#!/bin/bash
# simulate and eval end to end: the JSON contract, determinism (same seed -> same output;
# episodes are dealt by seed, so --worlds / --threads do not change results), --jammer none
# in every scenario, and eval of trained checkpoints, including a naive collector (trained
# without a jammer) in the jammer scenario, for which the rollout builds its own layout.
#   bash tests/cli/simulate_eval.sh UAVARENA_BINARY SOURCE_DIR
set -u

BIN=${1:?usage: simulate_eval.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=simulate_eval
source "$(dirname "$0")/../lib/common.bash"
start=$SECONDS

# check_json NAME EPISODES: $T/NAME.out is one JSON object with the eval contract's keys,
# `episodes` = EPISODES, rates in [0, 1] and each value inside its 95% interval (DR and APL
# null without a successful mission).
check_json() {
  python3 - "$T/$1.out" "$2" <<'EOF' || fail "$1: bad JSON output: $(head -c 1500 "$T/$1.out")"
import json, math, sys
text = open(sys.argv[1]).read()
j = json.loads(text)
assert isinstance(j, dict), "not an object"
for key in ["episodes", "sr", "dr", "cr", "apl", "sr_ci", "dr_ci", "cr_ci", "apl_ci"]:
    assert key in j, "missing key " + key
assert j["episodes"] == int(sys.argv[2]), "episodes = %r" % j["episodes"]
# DR and APL are over successful missions: null (with their intervals) when there is none.
undefined = {"dr", "apl"} if j["sr"] == 0 else set()
for key in undefined:
    assert j[key] is None and j[key + "_ci"] is None, "%s = %r without a success" % (key, j[key])
for key in {"sr", "dr", "cr"} - undefined:
    assert 0 <= j[key] <= 1, "%s = %r" % (key, j[key])
for key in {"sr", "dr", "cr", "apl"} - undefined:
    lo, hi = j[key + "_ci"]
    assert math.isfinite(lo) and math.isfinite(hi), key
    assert lo - 1e-9 <= j[key] <= hi + 1e-9, "%s = %r outside %r" % (key, j[key], [lo, hi])
EOF
}

# The results of a JSON output: everything but its provenance (which names the command and
# the policies as they were written), one key per line.
results() {
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); j.pop('provenance', None); print(json.dumps(j, indent=0, sort_keys=True))" "$T/$1.out"
}

# same A B: the same results; when the runs asked for the same thing (the same provenance),
# the whole output is identical too.
same() {
  [ "$(results "$1")" == "$(results "$2")" ] ||
    fail "$1 and $2 differ: $(diff <(results "$1") <(results "$2") | head -c 1500)"
}

differ() {
  [ "$(results "$1")" == "$(results "$2")" ] && fail "$1 and $2 are identical: $(cat "$T/$1.out")"
  return 0
}

# --- simulate: JSON, determinism, independence from worlds and threads. ---
run sim simulate --json --episodes 40 --seed 11
check_json sim 40
run sim_again simulate --json --episodes 40 --seed 11
same sim sim_again
cmp -s "$T/sim.out" "$T/sim_again.out" || fail "the same simulate twice printed different JSON"
run sim_w3t2 simulate --json --episodes 40 --seed 11 --worlds 3 --threads 2
same sim sim_w3t2
run sim_w64 simulate --json --episodes 40 --seed 11 --worlds 64
same sim sim_w64
run sim_seed12 simulate --json --episodes 40 --seed 12
differ sim sim_seed12
# The same config through an INI file gives the same result as flags.
printf '[iot]\ncount = 10\n[traffic]\ncount = 4\n' >"$T/small.ini"
run sim_ini simulate --json --episodes 40 --seed 11 --config "$T/small.ini"
run sim_flags simulate --json --episodes 40 --seed 11 --iot.count=10 --traffic.count=4
same sim_ini sim_flags
differ sim sim_ini

# --- eval with scripted policies. ---
run eval_greedy eval --collector greedy --episodes 40 --json --seed 11
check_json eval_greedy 40
# simulate and eval run the same episodes for the same seed.
run sim_none simulate --collector greedy --jammer none --json --episodes 40 --seed 11
same eval_greedy sim_none
for s in single swarm jammer; do
  run "eval_none_$s" eval --scenario.name=$s --collector greedy --jammer none --episodes 20 \
    --json --seed 11
  check_json "eval_none_$s" 20
done
run eval_chase eval --scenario.name=jammer --collector greedy --jammer chase --episodes 20 \
  --json --seed 11
check_json eval_chase 20
differ eval_chase eval_none_jammer

# --- a tiny trained collector (single scenario, no jammer). ---
"$BIN" train --out "$T/run" --train.total_steps=600 --train.checkpoint_every=300 \
  --train.eval_every=300 --train.eval_episodes=2 --train.hidden=16 \
  --d3qn.learning_starts=100 --d3qn.batch_size=8 >"$T/train.log" 2>&1 ||
  fail "tiny training failed: $(tail -5 "$T/train.log")"
[[ -s $T/run/policy.pt && -s $T/run/policy.json ]] || fail "training wrote no checkpoint"
run eval_ckpt eval --collector "$T/run" --episodes 20 --json --seed 11
check_json eval_ckpt 20
run eval_ckpt_pt eval --collector "$T/run/policy.pt" --episodes 20 --json --seed 11 --worlds 5
same eval_ckpt eval_ckpt_pt
# The naive collector under a chasing jammer: its sidecar has no jammer trace, the jammer
# scenario's collector layout has one; the rollout builds the checkpoint's layout for it.
run eval_naive_chase eval --scenario.name=jammer --collector "$T/run" --jammer chase \
  --episodes 20 --json --seed 11
check_json eval_naive_chase 20
# And in a mixture with a scripted collector, against a scripted mixture of jammers.
run eval_mix eval --scenario.name=jammer --collector "$T/run,greedy:2" \
  --jammer "chase,hover" --episodes 20 --json --seed 11
check_json eval_mix 20
# Per-episode CSV: a header and one line per episode.
run eval_csv eval --collector greedy --episodes 20 --seed 11 --episodes-csv "$T/episodes.csv"
[[ $(wc -l <"$T/episodes.csv") -eq 21 ]] || fail "episodes.csv has $(wc -l <"$T/episodes.csv") lines, expected 21"

echo "simulate_eval: all checks passed in $((SECONDS - start)) s"
