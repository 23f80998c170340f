# Shared by the shell tests (tests/cli/*.sh, tests/mpi/*.sh): a scratch directory $T that is
# removed on exit, `fail MESSAGE`, and `run NAME ARGS...`.
#   BIN=UAVARENA_BINARY; TEST_NAME=NAME; source tests/lib/common.bash
set -u
T=$(mktemp -d "${TMPDIR:-/tmp}/uavarena_${TEST_NAME:?}.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# run NAME ARGS...: `uavarena ARGS...` must exit 0; its stdout goes to $T/NAME.out, its
# stderr to $T/NAME.err.
run() {
  local name=$1
  shift
  "$BIN" "$@" >"$T/$name.out" 2>"$T/$name.err" ||
    fail "'uavarena $*' exited $?: $(tail -c 1500 "$T/$name.err")"
}
