#!/bin/bash
# robustness under mpirun: the BR trainings are spread over the ranks (job k on rank k % P)
# and every cell's episodes are shared; the BR snapshots, cells.csv and the result's players
# and cells are the same on 2 and 3 ranks as without mpirun.
#   bash tests/mpi/robustness.sh UAVARENA_BINARY SOURCE_DIR
BIN=${1:?usage: robustness.sh UAVARENA_BINARY SOURCE_DIR}
source "$(dirname "$0")/lib/common.bash"
export TMPDIR=$T

R=(robustness --world.size_m=300 --world.deadline_s=60 --world.departure_size_m=50
   --world.landing_size_m=50 --traffic.count=1 --iot.count=2 --iot.edge_margin_m=20
   --train.worlds=4 --train.hidden=16 --d3qn.learning_starts=100 --d3qn.batch_size=16
   --d3qn.replay_capacity=2000 --train.checkpoint_every=200 --seed 3
   --collectors evade,greedy --jammers chase --br-budget 200,400 --br-seeds 1 --episodes 8)

run ref "${R[@]}" --out "$T/ref"
for n in 2 3; do
  mpi $n r$n "${R[@]}" --out "$T/r$n"
  same "$T/ref/cells.csv" "$T/r$n/cells.csv"
  for f in "$T"/ref/br/*/policy_400.pt; do
    same "$f" "$T/r$n/br/$(basename "$(dirname "$f")")/policy_400.pt"
  done
  python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a['players']==b['players'] and a['cells']==b['cells']" \
    "$T/ref/result.json" "$T/r$n/result.json" || fail "$n ranks: result.json differs"
done
echo "mpi robustness: ok"
