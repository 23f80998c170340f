#!/bin/bash
# SIGKILL at seeded random times during train, league and tune; each resumed run must end
# exactly as the uninterrupted run does (tests/cli/kill_resume.py says what is compared).
#   bash tests/cli/kill_resume.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: kill_resume.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: kill_resume.sh UAVARENA_BINARY SOURCE_DIR}
exec python3 "$SRC/tests/cli/kill_resume.py" "$BIN"
