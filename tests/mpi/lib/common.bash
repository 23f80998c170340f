# Shared by tests/mpi/*.sh: skip (exit 77, ctest's SKIP_RETURN_CODE) when the binary was built
# without MPI; `mpi N ARGS...` runs `uavarena ARGS...` on N ranks on this machine (run, fail
# and the scratch directory $T come from tests/lib/common.bash).
#   source tests/mpi/lib/common.bash; BIN is the uavarena binary.
set -u
if ! "$BIN" --version 2>/dev/null | grep -q "MPI: yes"; then
  echo "SKIP: $BIN was built without MPI"
  exit 77
fi
command -v mpirun >/dev/null || { echo "FAIL: the binary has MPI but mpirun is missing" >&2; exit 1; }

TEST_NAME=mpi
source "$(dirname "${BASH_SOURCE[0]}")/../../lib/common.bash"
start=$SECONDS

# This machine only: shared memory between the ranks (TCP on the loopback interface as the
# fallback, and for mpirun's own channel), more ranks than cores allowed, no pinning (two
# tests under ctest -j2 must not pin their ranks to the same core), root allowed (CI).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_hwloc_base_binding_policy=none
MPIRUN=(mpirun --oversubscribe --bind-to none)

# mpi N NAME ARGS...: `mpirun -n N uavarena ARGS...` must exit 0; stdout in $T/NAME.out.
mpi() {
  local n=$1 name=$2
  shift 2
  "${MPIRUN[@]}" -n "$n" "$BIN" "$@" >"$T/$name.out" 2>"$T/$name.err" ||
    fail "'mpirun -n $n uavarena $*' exited $?: $(tail -c 1500 "$T/$name.err")"
}

# mpi_dies N NAME SPEC ARGS...: with UAVARENA_TEST_EXIT=SPEC (a rank exits during the work),
# `mpirun -n N uavarena ARGS...` must exit non-zero and say which rank ended the job.
mpi_dies() {
  local n=$1 name=$2 spec=$3
  shift 3
  UAVARENA_TEST_EXIT=$spec "${MPIRUN[@]}" -n "$n" "$BIN" "$@" >"$T/$name.out" 2>"$T/$name.err"
  local code=$?
  [ "$code" -ne 0 ] || fail "$name: a rank exited during the work but mpirun exited 0"
  grep -q "UAVARENA_TEST_EXIT: exiting at" "$T/$name.err" ||
    fail "$name: no message from the exiting rank: $(tail -c 1500 "$T/$name.err")"
  grep -q -i "exited\|abort\|terminat" "$T/$name.err" ||
    fail "$name: mpirun printed no message about the job's end: $(tail -c 1500 "$T/$name.err")"
}

# same FILE_A FILE_B: byte-identical.
same() {
  cmp -s "$1" "$2" || fail "$1 and $2 differ: $(diff "$1" "$2" | head -c 1500)"
}
