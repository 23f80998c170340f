#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, ASan + UBSan, no LibTorch) into build-fuzz/ and
# runs each for SECONDS (default 60), two at a time, from seed corpora made of the repository's
# own files (configs/*.ini, tests/data/orca/*.scn, fuzz/corpus/*). A crash stops the script
# with exit code 1 and leaves the input in build-fuzz/crash-* (commit it under
# tests/data/fuzz/TARGET/ and fix the bug: tests/arena/fuzz_scn_test.cpp and
# tests/players/... replay those files). Prints one summary line per target.
#   ./scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build-fuzz
cxx=$(command -v clang++ || command -v clang++-14 || true)
if [ -z "$cxx" ]; then
  echo "fuzz: clang++ not found (scripts/setup.sh installs clang)" >&2
  exit 1
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" \
  -DUAVARENA_WITH_TORCH=OFF -DUAVARENA_FUZZ=ON >/dev/null
targets=(config scn sidecar manifest)
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

work="$build/work"
rm -rf "$work"
for t in "${targets[@]}"; do mkdir -p "$work/corpus_$t"; done
cp configs/*.ini fuzz/corpus/config/* "$work/corpus_config/"
cp tests/data/orca/*.scn "$work/corpus_scn/"
cp fuzz/corpus/sidecar/* "$work/corpus_sidecar/"
cp fuzz/corpus/manifest/* "$work/corpus_manifest/"
for t in "${targets[@]}"; do
  cp tests/data/fuzz/"$t"/* "$work/corpus_$t/"  # earlier findings and edge cases
done

run() {
  local t=$1
  # -rss_limit_mb: a sidecar or manifest must not make the readers allocate without bound.
  (cd "$work" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "../fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=1024 -max_len=16384 \
    -print_final_stats=1 -artifact_prefix="../crash-$t-" "corpus_$t" >"log_$t.txt" 2>&1)
}
status=0
jobs=$(nproc)
pids=()
names=()
for t in "${targets[@]}"; do
  run "$t" &
  pids+=($!)
  names+=("$t")
  if [ ${#pids[@]} -ge "$jobs" ]; then
    for i in "${!pids[@]}"; do
      wait "${pids[$i]}" || { echo "fuzz: fuzz_${names[$i]} FOUND A CRASH, see $work/log_${names[$i]}.txt" >&2; status=1; }
    done
    pids=()
    names=()
  fi
done
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || { echo "fuzz: fuzz_${names[$i]} FOUND A CRASH, see $work/log_${names[$i]}.txt" >&2; status=1; }
done
for t in "${targets[@]}"; do
  log="$work/log_$t.txt"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  files=$(ls "$work/corpus_$t" | wc -l)
  if grep -q "^SUMMARY: \|deadly signal\|ERROR: libFuzzer" "$log"; then
    ran="stopped by a crash"
  else
    ran="${seconds} s"
  fi
  echo "fuzz: fuzz_$t: $ran, $execs executions, coverage $cov edges ($ft features), corpus $files inputs"
done
exit $status
