#!/usr/bin/env bash
# ModelRegression.VERSION: a short fixed-seed evaluation of one committed model must print
# exactly the JSON stored in tests/data/model_regression/VERSION.json, except
# provenance.binary (the binary's source commit, which every commit changes). A change that
# moves a model's behaviour fails here; scripts/regen_model_regression.sh stores the new
# figures on purpose (say so in the commit and in docs/results.md).
# usage: check.sh UAVARENA SOURCE_DIR VERSION [OUT.json]  (OUT: write the output, no check)
set -euo pipefail
bin=$1 src=$2 version=$3 out=${4:-}
cd "$src"  # the cases name models/ and configs/ relative to the repository root
line=$(grep -E "^$version " tests/data/model_regression/cases.txt) ||
  { echo "ModelRegression: no case '$version' in tests/data/model_regression/cases.txt" >&2; exit 1; }
read -r -a args <<<"${line#"$version" }"
actual=$("$bin" eval "${args[@]}" --episodes 50 --seed 1000 --json | python3 -c '
import json, sys
j = json.load(sys.stdin)
j["provenance"].pop("binary", None)
print(json.dumps(j, indent=2, sort_keys=True))')
if [[ -n $out ]]; then
  printf '%s\n' "$actual" >"$out"
  exit 0
fi
expected_file=tests/data/model_regression/$version.json
[[ -f $expected_file ]] || { echo "ModelRegression: $expected_file is missing (scripts/regen_model_regression.sh $version)" >&2; exit 1; }
if [[ "$actual" != "$(cat "$expected_file")" ]]; then
  echo "ModelRegression.$version: the evaluation moved (uavarena eval ${args[*]} --episodes 50 --seed 1000 --json):" >&2
  diff <(cat "$expected_file") <(printf '%s\n' "$actual") | head -40 >&2
  exit 1
fi
