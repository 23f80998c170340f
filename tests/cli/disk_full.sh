#!/bin/bash
# Unwritable outputs and a full disk. Every command that writes refuses an --out it cannot
# write before doing any work (exit 2, the message names the path); a disk that fills up in
# the middle of a training stops it at the next write (exit 2, "No space left on device")
# with the last checkpoint intact, and --resume then finishes it exactly as an uninterrupted
# run. Tests run as root, where chmod does not stop a write, so an unwritable --out is a
# path under a regular file, a device (/dev/full), or a read-only tmpfs mount; the full disk
# is a small tmpfs mount. Where mount is not permitted those parts print SKIP.
#   bash tests/cli/disk_full.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: disk_full.sh UAVARENA_BINARY SOURCE_DIR}
T=$(mktemp -d "${TMPDIR:-/tmp}/uavarena_disk_full.XXXXXX") || exit 1
MOUNTS=()
cleanup() {
  for m in "${MOUNTS[@]}"; do umount "$m" 2>/dev/null; done
  rm -rf "$T"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

TINY=(--seed 4 --world.size_m=300 --world.deadline_s=60 --world.departure_size_m=50
      --world.landing_size_m=50 --traffic.count=1 --iot.count=2 --iot.edge_margin_m=20
      --train.worlds=4 --train.hidden=16 --d3qn.learning_starts=100 --d3qn.batch_size=16
      --d3qn.replay_capacity=2000)
TRAIN=("${TINY[@]}" --train.total_steps=3000 --train.checkpoint_every=250 --train.eval_every=3000
       --train.eval_episodes=2)

# expect_refused NAME PATH_IN_MESSAGE COMMAND...: exit code 2, the message names the path.
expect_refused() {
  local name=$1 path=$2
  shift 2
  "$BIN" "$@" >"$T/o" 2>"$T/e"
  local code=$?
  [ $code -eq 2 ] || fail "$name: exit code $code, not 2: $(tail -c 400 "$T/e")"
  grep -qF "$path" "$T/e" || fail "$name: message does not name $path: $(cat "$T/e")"
}

# 1. --out under a regular file: cannot be created.
touch "$T/file"
B="$T/file/out"
expect_refused "train --out under a file" "$B" train "${TRAIN[@]}" --out "$B"
expect_refused "tune --out under a file" "$B" tune "${TINY[@]}" --tune.params=reward.data:1:20:10 \
  --tune.max_evals=2 --tune.budget_steps=200 --tune.train_seeds=1 --tune.eval_episodes=2 --out "$B"
expect_refused "league --out under a file" "$B" league --league.generations=1 \
  --league.collector_steps=300 --league.jammer_steps=300 --out "$B"
expect_refused "eval --episodes-csv under a file" "$B" eval --collector greedy --episodes 2 \
  --episodes-csv "$B/e.csv"
expect_refused "h2h --out under a file" "$T/file" h2h --collectors greedy --jammers none \
  --episodes 2 --out "$B/h.csv"
expect_refused "trajectory --out under a file" "$B" trajectory --out "$B/t"
expect_refused "report --out under a file" "$B" report --run "$T" --out "$B"
# A device is not a directory.
expect_refused "train --out /dev/full" "/dev/full" train "${TRAIN[@]}" --out /dev/full
echo "disk_full: unwritable --out refused before any work (8 commands)"

# 2. A read-only file system, and a full one (tmpfs mounts; root only).
M="$T/mnt"
mkdir -p "$M"
if ! mount -t tmpfs -o size=16m,mode=0755 tmpfs "$M" 2>"$T/e"; then
  echo "disk_full: SKIP read-only and full-disk cases: mount not permitted ($(head -c 200 "$T/e"))"
  exit 0
fi
MOUNTS+=("$M")
mount -o remount,ro "$M" || fail "cannot remount $M read-only"
expect_refused "train --out on a read-only file system" "$M/run" train "${TRAIN[@]}" --out "$M/run"
expect_refused "eval --episodes-csv on a read-only file system" "$M" eval --collector greedy \
  --episodes 2 --episodes-csv "$M/e.csv"
mount -o remount,rw "$M" || fail "cannot remount $M read-write"
echo "disk_full: read-only file system refused before any work"

# The reference: the same training on an ordinary disk.
"$BIN" train "${TRAIN[@]}" --out "$T/ref" >"$T/o" 2>"$T/e" || fail "reference train failed: $(tail -c 400 "$T/e")"

# Fill the disk once the first checkpoint exists; the run must stop at its next write.
"$BIN" train "${TRAIN[@]}" --out "$M/run" >"$T/o" 2>"$T/e" &
pid=$!
for _ in $(seq 1 600); do
  [ -e "$M/run/resume.bin" ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.02
done
[ -e "$M/run/resume.bin" ] || fail "full disk: no checkpoint appeared: $(tail -c 400 "$T/e")"
dd if=/dev/zero of="$M/filler" bs=64k >/dev/null 2>&1  # until ENOSPC
wait $pid
code=$?
[ $code -eq 2 ] || fail "full disk: train exit code $code, not 2: $(tail -c 400 "$T/e")"
grep -q "No space left on device" "$T/e" || fail "full disk: message does not say so: $(cat "$T/e")"
ls "$M/run" | grep -q '\.tmp\.' && fail "full disk: temporary files left behind: $(ls "$M/run")"
[ "$(tail -c 1 "$M/run/train.csv" | od -An -c | tr -d ' ')" == '\n' ] ||
  fail "full disk: train.csv ends in a partial record"
echo "disk_full: $(grep -o "uavarena train: error: .*" "$T/e" | cut -c1-200)"
# Free the space, resume: the result equals the uninterrupted run.
rm -f "$M/filler"
"$BIN" train "${TRAIN[@]}" --out "$M/run" --resume >"$T/o" 2>"$T/e" ||
  fail "full disk: --resume after freeing space failed: $(tail -c 400 "$T/e")"
cmp -s "$T/ref/policy.pt" "$M/run/policy.pt" || fail "full disk: resumed policy.pt differs from the reference"
cmp -s "$T/ref/train.csv" "$M/run/train.csv" || fail "full disk: resumed train.csv differs from the reference"
echo "disk_full: full disk stopped train at its next write (exit 2); --resume finished it identically"
echo "disk_full: ok"
