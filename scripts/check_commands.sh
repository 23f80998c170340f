#!/usr/bin/env bash
# Checks that the commands of the results pages still name the files they were run with.
# A command in docs/results.md or results/*/README.md that writes a JSON beside it
# (`build/uavarena eval ... --json > results/X/Y.json`) is checked: every model file it names
# (NAME.pt, in --collector / --jammer and their mixtures) must exist and have the sha256 that
# the JSON's provenance.policies recorded for that path. Then models/index.json must match
# models/ (scripts/model_index.py check). Exit 1 naming each mismatch.
# usage: scripts/check_commands.sh [ROOT]   (ROOT: the repository root, default this one)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
status=0
python3 - <<'PY' || status=1
import glob, hashlib, json, os, re, shlex, sys

pages = ["docs/results.md"] + sorted(glob.glob("results/*/README.md"))
problems, checked, unchecked = [], 0, 0
for page in pages:
    text = open(page).read()
    # Commands may continue over lines with a trailing backslash.
    text = re.sub(r"\\\n\s*", " ", text)
    for lineno, line in enumerate(text.split("\n"), 1):
        if "uavarena " not in line or ".pt" not in line:
            continue
        m = re.search(r">\s*(\S+\.json)", line)
        if not m:
            unchecked += 1
            continue
        out = m.group(1)
        cmd = line[: m.start()].strip().strip("`")
        try:
            words = shlex.split(cmd)
        except ValueError as e:
            problems.append(f"{page}: cannot read the command writing {out} ({e})")
            continue
        models = []
        for i, w in enumerate(words):
            value = None
            if w in ("--collector", "--jammer") and i + 1 < len(words):
                value = words[i + 1]
            elif w.startswith(("--collector=", "--jammer=")):
                value = w.split("=", 1)[1]
            if value:
                for entry in re.split(r"[,+]", value):
                    p = entry.rsplit(":", 1)[0] if re.search(r":[0-9.]+$", entry) else entry
                    if p.endswith(".pt"):
                        models.append(p)
        if not os.path.exists(out):
            problems.append(f"{page}: {out} (the JSON of a command) does not exist")
            continue
        recorded = {}
        for r in json.load(open(out)).get("provenance", {}).get("policies", []):
            if "path" in r:
                recorded[r["path"]] = r.get("sha256")
        for p in models:
            checked += 1
            if p not in recorded:
                problems.append(f"{page}: {out} records no checksum for {p}, which its command names")
            elif not os.path.exists(p):
                problems.append(f"{page}: {p} (named by the command of {out}) does not exist")
            else:
                now = hashlib.sha256(open(p, "rb").read()).hexdigest()
                if now != recorded[p]:
                    problems.append(f"{page}: {p} has sha256 {now[:16]}..., but {out} was made "
                                    f"with {recorded[p][:16]}...: the command now runs another file")
for p in problems:
    print("check_commands: " + p, file=sys.stderr)
print(f"check_commands: {checked} model files in commands checked against their JSON"
      f" ({unchecked} command lines name a model without a JSON that records checksums)")
sys.exit(1 if problems else 0)
PY
python3 scripts/model_index.py check models || status=1
exit $status
