#!/usr/bin/env bash
# Commits a checkpoint to models/ as a new immutable version, and points its short name at it:
#   models/NAME_vK.pt + NAME_vK.json   a copy of the checkpoint (the weights byte for byte);
#                                      the sidecar's provenance gains "validation" (seed,
#                                      episodes, choice rule) and "committed_as"
#   models/NAME.pt, NAME.json          git symlinks to them (unless --no-short-name)
#   models/index.json                  the version's checksum and the short name's history
# K is one more than the highest version of NAME in models/ (or --version K). Nothing is
# overwritten: an existing NAME_vK is an error. Then add a section to models/README.md and
# `git add models/`.
#
# usage: scripts/commit_model.sh CHECKPOINT NAME --validation-seed SEED --choice-rule TEXT
#          [--validation-episodes TEXT] [--version K] [--no-short-name] [--models DIR]
#          [--uavarena BIN]
# CHECKPOINT is DIR (DIR/policy.pt), X.pt or X.json. The checkpoint is loaded with
# `uavarena info` first (build/uavarena unless --uavarena), so a corrupt one is refused.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "commit_model: $*" >&2; exit 2; }
[[ $# -ge 2 ]] || usage
ckpt=$1 name=$2
shift 2
seed="" rule="" episodes="" version="" short=1 models=models bin="$root/build/uavarena"
while [[ $# -gt 0 ]]; do
  case $1 in
    --validation-seed) seed=${2:?}; shift 2 ;;
    --choice-rule) rule=${2:?}; shift 2 ;;
    --validation-episodes) episodes=${2:?}; shift 2 ;;
    --version) version=${2:?}; shift 2 ;;
    --no-short-name) short=0; shift ;;
    --models) models=${2:?}; shift 2 ;;
    --uavarena) bin=${2:?}; shift 2 ;;
    *) die "unknown option '$1'" ;;
  esac
done
[[ -n $seed && -n $rule ]] || die "--validation-seed and --choice-rule are required (the record of how this checkpoint was chosen)"
[[ $seed =~ ^[0-9]+$ ]] || die "--validation-seed must be an unsigned integer, got '$seed'"
[[ $name =~ ^[a-z][a-z0-9_]*[a-z0-9]$ && ! $name =~ _v[0-9]+$ ]] ||
  die "NAME must be lowercase letters, digits and _, without a _vK suffix (got '$name')"
case $ckpt in
  *.pt) weights=$ckpt sidecar=${ckpt%.pt}.json ;;
  *.json) weights=${ckpt%.json}.pt sidecar=$ckpt ;;
  *) weights=${ckpt%/}/policy.pt sidecar=${ckpt%/}/policy.json ;;
esac
[[ -f $weights && -f $sidecar ]] || die "$ckpt: not a checkpoint ($weights and $sidecar must exist)"
[[ -d $models ]] || die "$models: no such directory"
[[ -x $bin ]] || die "$bin: no uavarena binary (build it, or give --uavarena BIN)"
"$bin" info "$weights" >/dev/null || die "$ckpt: refused by uavarena info (above)"
if [[ -z $version ]]; then
  version=1
  for f in "$models/${name}"_v*.pt; do
    [[ -e $f ]] || continue
    k=${f##*_v}; k=${k%.pt}
    [[ $k =~ ^[0-9]+$ ]] && ((k >= version)) && version=$((k + 1))
  done
fi
[[ $version =~ ^[0-9]+$ ]] || die "--version must be a positive integer, got '$version'"
target=${name}_v$version
[[ ! -e $models/$target.pt && ! -e $models/$target.json ]] ||
  die "$models/$target.pt exists: a version is never overwritten (another --version, or none)"
sha=$(sha256sum "$weights" | cut -d' ' -f1)
cp "$weights" "$models/$target.pt.tmp"
python3 - "$sidecar" "$models/$target.json.tmp" "$seed" "$episodes" "$rule" "$models/$target.pt" "$ckpt" "$sha" <<'PY'
import json, sys
src, out, seed, episodes, rule, committed_as, ckpt, sha = sys.argv[1:]
sc = json.load(open(src))
prov = sc.get("provenance")
if not isinstance(prov, dict):
    prov = {"note": "the checkpoint's sidecar recorded no provenance when it was saved"}
prov["validation"] = {"seed": int(seed), "episodes": episodes or None, "choice_rule": rule}
prov["committed_as"] = committed_as
prov["committed_from"] = {"path": ckpt, "sha256": sha}
sc["provenance"] = prov
open(out, "w").write(json.dumps(sc, indent=2) + "\n")
PY
mv "$models/$target.pt.tmp" "$models/$target.pt"
mv "$models/$target.json.tmp" "$models/$target.json"
[[ $(sha256sum "$models/$target.pt" | cut -d' ' -f1) == "$sha" ]] || die "$models/$target.pt: the copy differs from $weights"
"$bin" info "$models/$target.pt" >/dev/null || die "$models/$target.pt: the committed copy does not load"
if ((short)); then
  ln -sfn "$target.pt" "$models/$name.pt"
  ln -sfn "$target.json" "$models/$name.json"
fi
python3 "$root/scripts/model_index.py" write "$models"
echo "committed $ckpt as $models/$target.pt (sha256 $sha)$( ((short)) && echo ", $models/$name.pt -> $target.pt")"
echo "next: a section in $models/README.md (command, choice), a regression case in"
echo "tests/data/model_regression/cases.txt (then scripts/regen_model_regression.sh $target),"
echo "and git add $models/$target.pt $models/$target.json $models/index.json$( ((short)) && echo " $models/$name.pt $models/$name.json")"
