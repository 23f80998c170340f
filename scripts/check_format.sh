#!/usr/bin/env bash
# Fails when a tracked .h or .cpp file differs from clang-format's output with the
# repository's .clang-format, and lists those files. Every tracked C++ file is the project's
# own (nothing is vendored). Used by .ci/run. To fix a file: clang-format -i FILE.
#   ./scripts/check_format.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null; then
  echo "check_format: clang-format not found (scripts/setup.sh installs it)" >&2
  exit 2
fi
differ=()
while IFS= read -r -d '' f; do
  clang-format --style=file --dry-run --Werror "$f" >/dev/null 2>&1 || differ+=("$f")
done < <(git ls-files -z -- '*.h' '*.cpp')
if [ ${#differ[@]} -gt 0 ]; then
  echo "check_format: ${#differ[@]} file(s) differ from clang-format ($(clang-format --version)):" >&2
  printf '  %s\n' "${differ[@]}" >&2
  exit 1
fi
echo "check_format: every tracked .h and .cpp file is clang-formatted"
