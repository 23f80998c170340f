#!/usr/bin/env python3
"""models/index.json: every committed model version and what each short name means now.

  model_index.py write [MODELS_DIR]   rewrite the index from the files (keeps each short name's
                                      "history", adding the current version when it is new)
  model_index.py check [MODELS_DIR]   exit 1, naming the file, when a version's weights differ
                                      from the checksum the index records, a version is missing
                                      from the index, or a short name is not a symlink to the
                                      version the index names

A version is NAME_vK.pt (+ NAME_vK.json), a regular file that never changes (docs/decisions.md,
"Model names"); a short name NAME.pt (+ NAME.json) is a git symlink to the current version.
"""
import hashlib
import json
import os
import re
import sys

VERSION = re.compile(r"^(?P<line>.+)_v(?P<k>\d+)\.pt$")


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def scan(models):
    versions, shorts = {}, {}
    for name in sorted(os.listdir(models)):
        path = os.path.join(models, name)
        if not name.endswith(".pt"):
            continue
        if os.path.islink(path):
            shorts[name[:-3]] = os.readlink(path)
        elif VERSION.match(name):
            sidecar = json.load(open(path[:-3] + ".json"))
            prov = sidecar.get("provenance") or {}
            versions[name[:-3]] = {
                "file": f"models/{name}",
                "sidecar": f"models/{name[:-3]}.json",
                "sha256": sha256(path),
                "bytes": os.path.getsize(path),
                "weights_fnv1a64": sidecar.get("weights_fnv1a64"),
                "role": sidecar.get("role"),
                "provenance": "recorded after the fact" if prov.get("recorded_after_the_fact")
                              else ("recorded at save time" if prov else "none"),
            }
        else:
            sys.exit(f"{path}: a model file must be a version (NAME_vK.pt) or a short name (a symlink)")
    return versions, shorts


def write(models):
    index_path = os.path.join(models, "index.json")
    old = json.load(open(index_path)) if os.path.exists(index_path) else {}
    versions, shorts = scan(models)
    short_names = {}
    for short, target in shorts.items():
        version = target[:-3]
        if version not in versions:
            sys.exit(f"{models}/{short}.pt: points to {target}, which is not a version in {models}")
        history = list(old.get("short_names", {}).get(short, {}).get("history", []))
        if not history or history[-1].get("version") != version:
            history.append({"version": version})
        short_names[short] = {"version": version, "file": versions[version]["file"],
                              "sha256": versions[version]["sha256"], "history": history}
    index = {"format": "uavarena-model-index", "format_version": 1,
             "note": old.get("note", ""), "short_names": short_names, "versions": versions}
    with open(index_path + ".tmp", "w") as f:
        f.write(json.dumps(index, indent=2) + "\n")
    os.replace(index_path + ".tmp", index_path)
    print(f"wrote {index_path}: {len(versions)} versions, {len(short_names)} short names")


def check(models):
    index_path = os.path.join(models, "index.json")
    index = json.load(open(index_path))
    versions, shorts = scan(models)
    problems = []
    for v, rec in versions.items():
        known = index["versions"].get(v)
        if known is None:
            problems.append(f"{rec['file']}: not in {index_path} (scripts/commit_model.sh adds it)")
        elif known["sha256"] != rec["sha256"]:
            problems.append(f"{rec['file']}: sha256 {rec['sha256']} differs from {known['sha256']} "
                            f"in {index_path}: a version's weights must never change")
    for v, known in index["versions"].items():
        if v not in versions:
            problems.append(f"{known['file']}: in {index_path} but missing")
    for s, rec in index["short_names"].items():
        target = shorts.get(s)
        if target != rec["version"] + ".pt":
            problems.append(f"models/{s}.pt: points to {target}, the index says {rec['version']}.pt")
        json_link = os.path.join(models, s + ".json")
        if not os.path.islink(json_link) or os.readlink(json_link) != rec["version"] + ".json":
            problems.append(f"models/{s}.json: must be a symlink to {rec['version']}.json")
    for s in shorts:
        if s not in index["short_names"]:
            problems.append(f"models/{s}.pt: a short name that {index_path} does not list")
    for p in problems:
        print("model index: " + p, file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"{index_path}: {len(versions)} versions and {len(shorts)} short names match the files")


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in ("write", "check"):
        sys.exit(__doc__)
    (write if sys.argv[1] == "write" else check)(sys.argv[2] if len(sys.argv) > 2 else "models")
