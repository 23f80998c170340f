#!/bin/bash
# eval, h2h and impact under mpirun: the same JSON and CSV on 1, 2 and 3 ranks as without
# mpirun (episodes are dealt by index and seed, not by rank), with scripted policies, a
# trained checkpoint and mixtures; a rank that exits during the work fails the job with a
# message and leaves no output file; a usage error exits 2 under mpirun too.
#   bash tests/mpi/eval_h2h.sh UAVARENA_BINARY SOURCE_DIR
BIN=${1:?usage: eval_h2h.sh UAVARENA_BINARY SOURCE_DIR}
source "$(dirname "$0")/lib/common.bash"
export TMPDIR=$T  # a killed rank's scratch directory stays inside $T

# A tiny trained collector (single scenario): its greedy acting is batched, so this checks that
# the batch a row is in (which differs with the rank count) does not change its action.
"$BIN" train --out "$T/run" --train.total_steps=600 --train.checkpoint_every=300 \
  --train.eval_every=300 --train.eval_episodes=2 --train.hidden=16 \
  --d3qn.learning_starts=100 --d3qn.batch_size=8 >"$T/train.log" 2>&1 ||
  fail "tiny training failed: $(tail -5 "$T/train.log")"

J=(--scenario.name=jammer --traffic.count=4 --iot.count=8)
# Each case without mpirun, then on some rank counts (each launch costs seconds: not all).
check_eval() {
  local case=$1 ranks=$2
  shift 2
  run "${case}_0" "$@" --json --seed 5 --episodes-csv "$T/${case}_0.csv"
  for n in $ranks; do
    mpi $n "${case}_$n" "$@" --json --seed 5 --episodes-csv "$T/${case}_$n.csv"
    same "$T/${case}_0.out" "$T/${case}_$n.out"
    same "$T/${case}_0.csv" "$T/${case}_$n.csv"
    [ "$(grep -vc '^eval: ' "$T/${case}_$n.err")" -eq 0 ] ||
      fail "$case on $n ranks printed more than progress on stderr: $(head -c 800 "$T/${case}_$n.err")"
  done
}
check_eval greedy_chase "1 2 3" eval "${J[@]}" --collector greedy --jammer chase --episodes 30
check_eval ckpt 2 eval --collector "$T/run" --episodes 30 --worlds 4
check_eval mix 3 eval "${J[@]}" --collector "$T/run,greedy:2" --jammer "chase,hover" --episodes 24
[ "$(wc -l <"$T/ckpt_2.csv")" -eq 31 ] || fail "episodes.csv of 30 episodes has $(wc -l <"$T/ckpt_2.csv") lines"

# h2h: every cell's episodes shared between the ranks; the CSV on stdout and in --out.
H=(h2h "${J[@]}" --collectors "greedy,$T/run" --jammers "none,chase" --episodes 12 --seed 9)
run h2h_0 "${H[@]}" --out "$T/h2h_0.csv"
for n in 2 3; do
  mpi $n h2h_$n "${H[@]}" --out "$T/h2h_$n.csv"
  same "$T/h2h_0.out" "$T/h2h_$n.out"
  same "$T/h2h_0.csv" "$T/h2h_$n.csv"
done

# impact: the same list of cells x episodes shared between the ranks (7 episodes x 4 cells on
# 3 ranks: slices that end inside cells).
I=(impact "${J[@]}" --collectors "greedy,$T/run" --jammers none,chase --episodes 7 --seed 4 --csv)
run impact_0 "${I[@]}"
[ "$(wc -l <"$T/impact_0.out")" -eq 5 ] || fail "impact of 2 x 2 cells printed $(wc -l <"$T/impact_0.out") lines, not 5"
for n in 2 3; do
  mpi $n impact_$n "${I[@]}"
  same "$T/impact_0.out" "$T/impact_$n.out"
done

# Rank 1 dies before its episodes are gathered: mpirun fails, nothing is written.
mpi_dies 2 eval_dies 1:eval:1 eval --collector greedy --episodes 10 --json --episodes-csv "$T/dead.csv"
[ ! -e "$T/dead.csv" ] || fail "a failed job wrote its episodes CSV"

# Bad input under mpirun: exit code 2 and the message.
"${MPIRUN[@]}" -n 2 "$BIN" eval --episodes 3 >"$T/bad.out" 2>"$T/bad.err"
code=$?
[ "$code" -eq 2 ] || fail "missing --collector under mpirun: exit code $code, not 2"
grep -q "missing --collector" "$T/bad.err" || fail "missing --collector under mpirun: no message: $(head -c 800 "$T/bad.err")"

echo "mpi eval_h2h: all checks passed in $((SECONDS - start)) s"
