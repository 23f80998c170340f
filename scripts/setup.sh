#!/usr/bin/env bash
# Installs what is missing (Debian 12, as root) and builds uavarena into build/.
# Used by the README's two commands and by CI; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make libeigen3-dev libtorch-dev libopenblas0-pthread libopenblas-dev
          libnlopt-cxx-dev libboost-program-options-dev libgtest-dev libbenchmark-dev
          nlohmann-json3-dev gnuplot-nox python3  # python3: the CLI tests read JSON with it
          clang libclang-rt-14-dev  # clang + compiler-rt: the libFuzzer targets (scripts/fuzz.sh)
          clang-format  # the formatting check of CI (scripts/check_format.sh)
          libopenmpi-dev openmpi-bin  # MPI scale-out (docs/scaling.md) and its tests
          pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (docs/python.md)
          python3-torch  # its PyTorch example (python/examples/torch_q_network.py), tested
          chromium)  # headless, for the replay page's browser test (tests/cli/replay_browser.sh)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# LibTorch links the system BLAS; make sure the alternative points at OpenBLAS, not the
# several-times-slower reference BLAS.
openblas=/usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3
if [ -e "$openblas" ]; then
  update-alternatives --set libblas.so.3-x86_64-linux-gnu "$openblas" >/dev/null 2>&1 || true
  lapack=/usr/lib/x86_64-linux-gnu/openblas-pthread/liblapack.so.3
  [ -e "$lapack" ] && update-alternatives --set liblapack.so.3-x86_64-linux-gnu "$lapack" >/dev/null 2>&1 || true
fi

# UAVARENA_WERROR=ON|OFF in the environment (.ci/run sets ON) is passed to CMake; unset, the
# build keeps its cached value (OFF on a fresh build/), so that the README's commands after a
# CI run do not rebuild everything with other flags.
werror=()
[ -n "${UAVARENA_WERROR:-}" ] && werror=(-DUAVARENA_WERROR="$UAVARENA_WERROR")
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${werror[@]}" >/dev/null
cmake --build build -j"$(nproc)"
