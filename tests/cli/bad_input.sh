#!/bin/bash
# Bad input on the command line: every case must exit with code 2 and print a message that
# names the offending key, file or line; a failing `train` writes nothing; `train` refuses an
# --out that already holds a run (without --resume) and leaves it untouched; --help exits 0.
#   bash tests/cli/bad_input.sh UAVARENA_BINARY SOURCE_DIR
# The binary needs about a second to start (LibTorch), so the cases run a few at a time in
# the background and are checked afterwards, in the order they are listed.
set -u

BIN=${1:?usage: bad_input.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: bad_input.sh UAVARENA_BINARY SOURCE_DIR}
PARALLEL=${UAVARENA_TEST_PARALLEL:-3}
TEST_NAME=bad_input
source "$(dirname "$0")/../lib/common.bash"
mkdir -p "$T/cases"

NAMES=() RCS=() PATTERNS=() COMMANDS=()

throttle() {
  while (($(jobs -rp | wc -l) >= PARALLEL)); do wait -n; done
}

# expect NAME RC PATTERNS ARGS...: runs `uavarena ARGS...` in the background; later checks
# the exit code is RC and the output (stdout + stderr) holds every '|'-separated PATTERN.
expect() {
  local name=$1 rc=$2 patterns=$3
  shift 3
  NAMES+=("$name") RCS+=("$rc") PATTERNS+=("$patterns") COMMANDS+=("$*")
  throttle
  ("$BIN" "$@" >"$T/cases/$name.out" 2>&1
    echo $? >"$T/cases/$name.rc") &
}

check_all() {
  wait
  local i name rc pattern
  for i in "${!NAMES[@]}"; do
    name=${NAMES[$i]}
    rc=$(cat "$T/cases/$name.rc" 2>/dev/null || echo missing)
    if [[ $rc != "${RCS[$i]}" ]]; then
      fail "$name: 'uavarena ${COMMANDS[$i]}' exited $rc, expected ${RCS[$i]}; output:
$(head -c 2000 "$T/cases/$name.out")"
    fi
    IFS='|' read -r -a pats <<<"${PATTERNS[$i]}"
    for pattern in "${pats[@]}"; do
      grep -qF -- "$pattern" "$T/cases/$name.out" ||
        fail "$name: output of 'uavarena ${COMMANDS[$i]}' does not name '$pattern'; output:
$(head -c 2000 "$T/cases/$name.out")"
    done
  done
  NAMES=() RCS=() PATTERNS=() COMMANDS=()
}

start=$SECONDS
TINY=(--train.total_steps=600 --train.checkpoint_every=300 --train.eval_every=300
  --train.eval_episodes=2 --train.hidden=16 --d3qn.learning_starts=100 --d3qn.batch_size=8)

# --- Fixtures: a tiny collector run and a tiny jammer run (in parallel). ---
"$BIN" train --out "$T/run" "${TINY[@]}" >"$T/train_run.log" 2>&1 &
p1=$!
"$BIN" train --out "$T/jam" --scenario.name=jammer --train.role=jammer --collector greedy \
  "${TINY[@]}" >"$T/train_jam.log" 2>&1 &
p2=$!
wait $p1 || fail "tiny collector training failed: $(tail -5 "$T/train_run.log")"
wait $p2 || fail "tiny jammer training failed: $(tail -5 "$T/train_jam.log")"
# train --role jammer imitates guard by default (players/train_config.h).
grep -q "^demo_policy = guard$" "$T/jam/config.ini" ||
  fail "the tiny jammer run did not default to guard imitation: $(grep demo_policy "$T/jam/config.ini")"
for f in policy.pt policy.json resume.bin train.csv; do
  [[ -s $T/run/$f ]] || fail "tiny training did not write $T/run/$f"
done

printf '[foo]\nbar = 1\n' >"$T/unknown.ini"
cp -r "$T/run" "$T/truncated"
head -c 1000 "$T/run/policy.pt" >"$T/truncated/policy.pt"
cp -r "$T/run" "$T/foreign_weights"
head -c "$(stat -c %s "$T/run/policy.pt")" /dev/urandom >"$T/foreign_weights/policy.pt"
cp -r "$T/run" "$T/foreign_sidecar"
head -c 3000 /dev/urandom >"$T/foreign_sidecar/policy.json"
head -c 4096 /dev/urandom >"$T/random.pt"
cp "$T/random.pt" "$T/random.json"
SCN=$SRC/tests/data/orca/crossing_1.scn
[[ -f $SCN ]] || fail "missing $SCN"
sed '5s/.*/agent 1 2 three/' "$SCN" >"$T/bad_line.scn"
printf 'orca-scenario 1\ntime_step 0.25\nsteps 10\nbogus 1 2 3\n' >"$T/bad_keyword.scn"

# --- Config keys. Unknown keys (flag and INI file) on every command; each bad value on one
# of the four commands that take scenario keys, in turn, so each command is seen to validate
# (UAVARENA_TEST_FULL=1: every value on every command; the binary's start-up, about a
# second of CPU per case, is what keeps the default run short). ---
FULL=${UAVARENA_TEST_FULL:-0}
VALUE_CASES=(
  "negative-iot-count|iot.count|--iot.count=-1"
  "nan-step|world.step_s|--world.step_s=nan"
  "zero-radius|collector.radius_m|--collector.radius_m=0"
  "departure-outside|world.departure_size_m|--world.departure_size_m=5000"
  "unknown-scenario|scenario.name|--scenario.name=nosuch"
  "not-a-number|traffic.count|--traffic.count=many"
  "unknown-action-mask|obs.action_mask|--obs.action_mask=sideways"
  "negative-mask-clearance|obs.action_mask_clearance_m|--obs.action_mask_clearance_m=-1"
  "huge-world|world.size_m|--world.size_m=1e12"
)
i=0
for cmd in simulate eval train bench; do
  extra=()
  [[ $cmd == eval ]] && extra=(--collector greedy)
  [[ $cmd == train ]] && extra=(--out "$T/never_$cmd" "${TINY[@]}")
  expect "$cmd-unknown-flag" 2 "foo.bar" $cmd "${extra[@]}" --foo.bar=1
  expect "$cmd-unknown-ini-key" 2 "foo.bar|$T/unknown.ini" $cmd "${extra[@]}" \
    --config "$T/unknown.ini"
  j=0
  for c in "${VALUE_CASES[@]}"; do
    IFS='|' read -r name pattern arg <<<"$c"
    if [[ $FULL == 1 || $((j % 4)) == "$i" ]]; then
      expect "$cmd-$name" 2 "$pattern" $cmd "${extra[@]}" "$arg"
    fi
    j=$((j + 1))
  done
  i=$((i + 1))
done
expect orca-unknown-flag 2 "foo.bar" orca --foo.bar=1 "$SCN"
expect orca-unknown-ini-key 2 "foo.bar|$T/unknown.ini" orca --config "$T/unknown.ini" "$SCN"
expect simulate-missing-ini 2 "$T/none.ini" simulate --config "$T/none.ini"
[[ $FULL == 1 ]] && expect help 0 "simulate|eval|train|orca|bench" --help
expect simulate-negative-episodes 2 "episodes" simulate --episodes -3
expect eval-negative-episodes 2 "episodes" eval --collector greedy --episodes=-3
expect simulate-huge-worlds 2 "worlds" simulate --worlds 4294967297
expect train-negative-steps 2 "train.total_steps" train --out "$T/never_steps" \
  "${TINY[@]}" --train.total_steps=-3
expect train-expert-without-policy 2 "d3qn.expert_weight" train --out "$T/never_expert" \
  "${TINY[@]}" --d3qn.expert_weight=1
expect train-negative-expert-margin 2 "expert_margin" train --out "$T/never_margin" \
  "${TINY[@]}" --train.demo_policy=greedy --d3qn.expert_weight=1 --d3qn.expert_margin=-1
expect bench-negative-repeats 2 "repeats" bench --repeats -3
expect simulate-stray-argument 2 "unexpected argument 'episodes'" simulate episodes 10
expect eval-stray-argument 2 "unexpected argument 'chase'" eval --collector greedy chase
expect eval-none-collector-member 2 "'none'|jammer mixture" eval --collector greedy,none
expect train-none-collector-member 2 "'none'|jammer mixture" train --out "$T/never_none" \
  --train.role=jammer --scenario.name=jammer --collector greedy:0.5,none:0.5 "${TINY[@]}"
expect eval-random-buildings 2 "obstacles.random_buildings" eval --collector greedy \
  --obstacles.random_buildings=-1
expect eval-buildings-block-pentagon 2 "obs.max_buildings" eval --collector greedy \
  --obs.max_buildings=4 --obstacles.polygons="100 100 200 100 250 150 200 200 100 200"
# --- The league's per-role settings and generation-0 lists; exploit's budgets. ---
expect league-role-key-in-train 2 "d3qn.epsilon_start|league.collector_" league \
  --out "$T/never_league_eps" --d3qn.epsilon_start=0.5
expect league-bad-warm-start 2 "league.jammer_warm_start" league --out "$T/never_league_ws" \
  --league.jammer_warm_start=sideways
expect league-duplicate-initial 2 "league.initial_jammer|twice" league \
  --out "$T/never_league_dup" --league.initial_jammer=chase,chase
expect exploit-descending-budgets 2 "budget|ascending" exploit --collector greedy \
  --budget 500,100 --out "$T/never_exploit_b"
expect exploit-unknown-teacher 2 "nosuch" exploit --collector greedy --budget 100 \
  --teacher nosuch --out "$T/never_exploit_t"
expect train-resume-nothing 2 "$T/never_resume|resume" train --out "$T/never_resume" --resume \
  "${TINY[@]}"
check_all

# --- Checkpoints: eval, and train's opponent. ---
expect eval-missing-checkpoint 2 "$T/nope" eval --collector "$T/nope/policy.pt"
expect eval-truncated-checkpoint 2 "$T/truncated/policy.pt" eval --collector "$T/truncated"
expect eval-foreign-weights 2 "$T/foreign_weights/policy.pt" eval \
  --collector "$T/foreign_weights/policy.pt"
[[ $FULL == 1 ]] && expect eval-foreign-sidecar 2 "$T/foreign_sidecar/policy.json" eval \
  --collector "$T/foreign_sidecar"
expect eval-random-bytes 2 "$T/random" eval --collector "$T/random.pt"
expect eval-jammer-as-collector 2 "$T/jam|jammer" eval --collector "$T/jam"
expect eval-collector-as-jammer 2 "$T/run|collector" eval --scenario.name=jammer \
  --collector greedy --jammer "$T/run"
JT=(train --scenario.name=jammer --train.role=jammer "${TINY[@]}")
expect train-missing-checkpoint 2 "$T/nope" "${JT[@]}" --out "$T/never_a" --collector "$T/nope"
expect train-jammer-as-collector 2 "$T/jam|jammer" "${JT[@]}" --out "$T/never_c" \
  --collector "$T/jam"
# --- The jammer's game: reward mode, flags without a jammer, warm starts across layouts. ---
expect train-jammer-unknown-reward-mode 2 "jammer_reward.mode|proxy" "${JT[@]}" \
  --out "$T/never_m" --collector greedy --jammer_reward.mode=proxy
expect eval-jammer-flags-without-jammer 2 "obs.jammer_action_mask|no jammer" eval \
  --collector greedy --obs.jammer_action_mask=traffic
expect eval-jammer-horizon-without-jammer 2 "obs.jammer_action_mask_horizon_s|no jammer" eval \
  --collector greedy --obs.jammer_action_mask_horizon_s=3
expect eval-negative-jammer-horizon 2 "obs.jammer_action_mask_horizon_s" eval \
  --collector greedy --jammer chase --obs.jammer_action_mask_horizon_s=-1
expect train-lookahead-swarm 2 "train.lookahead_every|collector.count" train --out "$T/never_lk" \
  "${TINY[@]}" --scenario.name=swarm --train.lookahead_every=5 --train.demo_policy=greedy \
  --d3qn.expert_weight=1
expect train-lookahead-bad-base 2 "train.lookahead_base" train --out "$T/never_lb" "${TINY[@]}" \
  --train.lookahead_every=5 --train.demo_policy=greedy --d3qn.expert_weight=1 \
  --train.lookahead_base=oracle
expect train-init-other-role 2 "$T/jam|jammer" train --out "$T/never_i" "${TINY[@]}" \
  --train.init="$T/jam"
expect train-init-unmappable-layout 2 "$T/jam/policy.json|devices" "${JT[@]}" \
  --out "$T/never_l" --collector greedy --obs.max_devices=30 --train.init="$T/jam"
# A committed policy from before the flags' horizon and the buildings block: its sidecar's
# observation_spec still fixes both.
expect eval-horizon-of-an-older-policy 2 "obs.action_mask_horizon_s|fixes it" eval \
  --collector "$SRC/models/collector_single.pt" --episodes 2 --obs.action_mask_horizon_s=3
expect eval-buildings-of-an-older-policy 2 "obs.max_buildings|fixes it" eval \
  --collector "$SRC/models/collector_single.pt" --episodes 2 --obs.max_buildings=8

# --- orca. ---
expect orca-missing-file 2 "$T/none.scn" orca "$T/none.scn"
expect orca-bad-line 2 "$T/bad_line.scn|line 5" orca "$T/bad_line.scn"
[[ $FULL == 1 ]] && expect orca-bad-keyword 2 "$T/bad_keyword.scn|line 4" orca "$T/bad_keyword.scn"

# --- --help on every command. ---
for cmd in simulate eval train orca bench; do
  expect "$cmd-help" 0 "usage: uavarena $cmd" $cmd --help
done
check_all

# A failing train wrote nothing.
for d in "$T"/never_*; do
  [[ -e $d ]] && fail "a train that failed on bad input created $d"
done

# --- train into an --out that already holds a run, without --resume. ---
(cd "$T/run" && find . -type f | sort | xargs sha256sum) >"$T/before.sha"
expect train-existing-run 2 "$T/run|--resume" train --out "$T/run" "${TINY[@]}"
check_all
(cd "$T/run" && find . -type f | sort | xargs sha256sum) >"$T/after.sha"
diff "$T/before.sha" "$T/after.sha" >&2 ||
  fail "train without --resume changed files of the existing run in $T/run"

# --- --resume with another seed or setting than the run was started with. ---
expect train-resume-other-seed 2 "config.ini|seed = 1|seed = 5" train --out "$T/run" --resume --seed 5 "${TINY[@]}"
expect train-resume-other-key 2 "config.ini|data = 40" train --out "$T/run" --resume --reward.data=40 "${TINY[@]}"
check_all
(cd "$T/run" && find . -type f | sort | xargs sha256sum) >"$T/after_resume.sha"
diff "$T/before.sha" "$T/after_resume.sha" >&2 ||
  fail "a refused --resume changed files of the run in $T/run"

echo "bad_input: all cases passed in $((SECONDS - start)) s"
