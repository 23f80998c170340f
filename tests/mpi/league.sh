#!/bin/bash
# A tiny league under mpirun: the same manifest.json, payoff.csv and meta/ on 2 and 3 ranks as
# without mpirun (same seed); a rank that dies during an evaluation or a training fails the
# job with a message, and --resume (on any rank count) then completes it with the same result
# as the uninterrupted run.
#   bash tests/mpi/league.sh UAVARENA_BINARY SOURCE_DIR
BIN=${1:?usage: league.sh UAVARENA_BINARY SOURCE_DIR}
source "$(dirname "$0")/lib/common.bash"
export TMPDIR=$T  # a killed rank's scratch directory stays inside $T

# The tiny jammer scenario and training of tests/tiny_configs.h; 2 generations.
cat >"$T/tiny.ini" <<'INI'
seed = 3
[scenario]
name = jammer
[world]
size_m = 400
deadline_s = 80
[traffic]
count = 2
[iot]
count = 3
[obs]
max_devices = 4
[jammer]
start_min_distance_m = 150
flight_time_s = 80
[train]
worlds = 4
hidden = 16
checkpoint_every = 300
[d3qn]
learning_starts = 200
replay_capacity = 2000
batch_size = 16
target_update_interval = 50
[league]
generations = 2
eval_episodes = 10
eval_worlds = 4
collector_steps = 600
jammer_steps = 600
INI

# same_league A B: the files that are a function of config and seed (not league.log, nor the
# trainings' timing in summary.json) are byte-identical.
# A member's sidecar also: but for its provenance's command line, which names each run's --out
# (the paths inside the league are recorded relative to it, the same on every rank).
same_league() {
  for f in manifest.json payoff.csv meta/gen_000.json meta/gen_001.json meta/gen_002.json \
    policies/c2.pt policies/j2.pt policies/j1.run/train.csv; do
    same "$1/$f" "$2/$f"
  done
  python3 - "$1/policies/j2.json" "$2/policies/j2.json" <<'PY' || fail "$1/policies/j2.json and $2/policies/j2.json differ: $(diff "$1/policies/j2.json" "$2/policies/j2.json" | head -c 1500)"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["provenance"]["command_line"] and b["provenance"]["command_line"]
for j in (a, b):
    j["provenance"].pop("command_line")
assert a == b
PY
}

run ref league --config "$T/tiny.ini" --out "$T/ref"
for n in 2 3; do
  mpi $n l$n league --config "$T/tiny.ini" --out "$T/l$n"
  same_league "$T/ref" "$T/l$n"
  grep -q "training j1 .*(on rank 1)" "$T/l$n/league.log" ||
    fail "on $n ranks, j1 was not trained on rank 1: $(cat "$T/l$n/league.log")"
  # The printed table too (the last line names the directory).
  diff <(head -n -1 "$T/ref.out") <(head -n -1 "$T/l$n.out") >/dev/null ||
    fail "the league's table differs on $n ranks: $(diff "$T/ref.out" "$T/l$n.out" | head -c 800)"
done

# Rank 1 dies before its share of generation 1's second cell is gathered; resume on 2 ranks.
mpi_dies 2 dies_cell 1:league-cell:3 league --config "$T/tiny.ini" --out "$T/k1"
grep -q '"progress": {' "$T/k1/manifest.json" || fail "the killed league is not in progress"
mpi 2 resume1 league --config "$T/tiny.ini" --out "$T/k1" --resume
same_league "$T/ref" "$T/k1"

# Rank 1 dies as it starts its second training (j2); resume without mpirun.
mpi_dies 3 dies_train 1:league-train:2 league --config "$T/tiny.ini" --out "$T/k2"
grep -q "gen 2: trained c2" "$T/k2/league.log" || fail "c2 (rank 0) should be ready before j2 died"
run resume2 league --config "$T/tiny.ini" --out "$T/k2" --resume
same_league "$T/ref" "$T/k2"

echo "mpi league: all checks passed in $((SECONDS - start)) s"
