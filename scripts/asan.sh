#!/usr/bin/env bash
# Builds the LibTorch-free layer (arena/ and its tests) with AddressSanitizer and
# UndefinedBehaviorSanitizer into build-asan/ and runs its tests there. Any ASan or UBSan
# report fails the run (-fno-sanitize-recover=all). Used by .ci/run after the main tests.
#   ./scripts/asan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DUAVARENA_WITH_TORCH=OFF \
  -DUAVARENA_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)" --target arena_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j"$(nproc)"
