#!/bin/bash
# `uavarena replay` without a browser (tests/cli/replay_browser.sh opens the pages):
#   1. data: the page's embedded episode equals `trajectory --json` for the same seed, players
#      and keys (a jammed episode and a swarm's), frame by frame, and its outcome is eval's
#      (episode 0 of `eval --seed S`, and --episode N the Nth of eval's --episodes-csv);
#   2. self-contained: no URL, no external script, style or image in the page; the title is
#      escaped;
#   3. bad input: exit code 2 with a message naming the problem, and no file left (nor an
#      existing one changed).
#   bash tests/cli/replay.sh UAVARENA_BINARY SOURCE_DIR
set -u

BIN=${1:?usage: replay.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: replay.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=replay
source "$(dirname "$0")/../lib/common.bash"
cd "$SRC" || fail "no source dir $SRC"

JAM=(--collector models/collector_jammer_aware.pt --jammer models/jammer.pt
  --scenario.name=jammer --seed 5)
SWARM=(--config configs/swarm.ini --collector greedy --seed 2)

# 1. Data: page == trajectory --json, outcome == eval.
run jam_traj trajectory "${JAM[@]}" --json "$T/jam.json"
run jam_page replay "${JAM[@]}" --out "$T/jam.html"
run jam_eval eval "${JAM[@]}" --episodes 1 --json
run swarm_traj trajectory "${SWARM[@]}" --json "$T/swarm.json"
run swarm_page replay "${SWARM[@]}" --out "$T/swarm.html" --title '</script><b>"swarm" & co'
run swarm_eval eval "${SWARM[@]}" --episodes 1 --json
run third_page replay "${JAM[@]}" --episode 2 --out "$T/third.html"
run third_eval eval "${JAM[@]}" --episodes 3 --episodes-csv "$T/third.csv"

python3 - "$T" <<'EOF' || fail "the pages' data disagree with trajectory or eval"
import csv, json, re, sys
T = sys.argv[1]

def embedded(path):
    page = open(path).read()
    m = re.search(r'<script id="episode" type="application/json">(.*?)</script>', page, re.S)
    assert m, path + ": no embedded episode"
    return page, json.loads(m.group(1))

def check(name, expect_collectors):
    page, data = embedded(f"{T}/{name}.html")
    trajectory = json.load(open(f"{T}/{name}.json"))
    assert data == trajectory, f"{name}: the page's episode differs from trajectory --json"
    frames, out = data["frames"], data["outcome"]
    assert len(frames) == out["steps"] + 1, f"{name}: {len(frames)} frames, {out['steps']} steps"
    assert abs(frames[-1]["t"] - out["steps"] * data["scenario"]["step_s"]) < 1e-9
    for f in frames:
        assert len(f["collectors"]) == expect_collectors and len(f["links"]) == expect_collectors
        assert len(f["remaining"]) == len(data["devices"])
    assert abs(frames[-1]["collected"] - out["bits_collected"]) <= 1, name
    ev = json.loads(open(f"{T}/{name}_eval.out").read())
    assert ev["sr"] == (1.0 if out["success"] else 0.0), (name, ev["sr"], out)
    assert ev["cr"] == (1.0 if out["collision"] else 0.0), (name, ev["cr"], out)
    assert ev["dr"] == (out["data_rate"] if out["success"] else None), (name, ev["dr"], out)
    assert ev["score"] == out["mission_score"], (name, ev["score"], out)
    # Self-contained: nothing to fetch.
    for pattern in [r"https?://", r"\ssrc\s*=", r"<link\b", r"url\(", r"@import", r"fetch\(",
                    r"XMLHttpRequest", r"<img\b", r"<iframe\b"]:
        assert not re.search(pattern, page), f"{name}: the page has {pattern}"
    return page, data

page, data = check("jam", 1)
assert data["scenario"]["has_jammer"] and data["frames"][0]["jammer"] is not None
# The jammer cuts links in this episode: in some frame the link's SINR is below the threshold
# while its SNR (without the jammer) is not.
threshold = data["scenario"]["sinr_threshold_db"]
links = [f["links"][0] for f in data["frames"] if f["links"][0]]
assert all(l["sinr_db"] <= l["snr_db"] for l in links), "a jammer that helps a link"
assert any(l["sinr_db"] < threshold <= l["snr_db"] for l in links), "no jammed link"
page, data = check("swarm", 2)
assert "&lt;/script&gt;&lt;b&gt;&quot;swarm&quot; &amp; co" in page, "title not escaped"
assert len({d["group"] for d in data["devices"]}) == 2, "the swarm's devices are not in 2 groups"

# --episode 2 is the third episode of eval's numbering.
_, third = embedded(f"{T}/third.html")
row = list(csv.DictReader(open(f"{T}/third.csv")))[2]
assert row["episode"] == "2" and third["episode"] == 2
assert int(row["steps"]) == third["outcome"]["steps"], (row, third["outcome"])
assert int(row["success"]) == int(third["outcome"]["success"])
assert abs(float(row["bits_collected"]) - third["outcome"]["bits_collected"]) <= 1e-5 * max(1, float(row["bits_collected"]))
EOF

# 3. Bad input: exit 2, the message names the problem, nothing written.
mkdir -p "$T/bad" "$T/adir"
touch "$T/afile"
head -c 2000 models/collector_jammer_aware.pt >"$T/bad/truncated.pt"
cp models/collector_jammer_aware.json "$T/bad/truncated.json"
echo "keep me" >"$T/bad/keep.html"
# refused NAME PATTERN OUT ARGS...: exit 2, PATTERN in stderr, OUT not created.
refused() {
  local name=$1 pattern=$2 out=$3
  shift 3
  "$BIN" replay "$@" >"$T/o" 2>"$T/e"
  local code=$?
  [ $code -eq 2 ] || fail "$name: exit code $code, not 2: $(tail -c 400 "$T/e")"
  grep -qF -- "$pattern" "$T/e" || fail "$name: message lacks '$pattern': $(cat "$T/e")"
  [ -z "$out" ] || [ ! -e "$out" ] || fail "$name: $out was written"
}
refused "no --out" "missing --out" "" --collector greedy
refused "no --collector" "missing --collector" "$T/bad/a.html" --out "$T/bad/a.html"
refused "unknown policy" "nosuchpolicy" "$T/never" --collector nosuchpolicy --out "$T/never/a.html"
refused "--out a directory" "is a directory" "" --collector greedy --out "$T/adir"
refused "--out under a file" "$T/afile" "$T/afile/a.html" --collector greedy --out "$T/afile/a.html"
refused "jammer without its scenario" "scenario.name" "$T/bad/b.html" --collector greedy \
  --jammer chase --scenario.name=single --out "$T/bad/b.html"
refused "negative episode" "episode" "$T/bad/c.html" --collector greedy --episode -1 --out "$T/bad/c.html"
refused "bad key value" "iot.count" "$T/bad/d.html" --collector greedy --iot.count=-3 --out "$T/bad/d.html"
refused "unknown key" "no.such_key" "$T/bad/e.html" --collector greedy --no.such_key=1 --out "$T/bad/e.html"
refused "bad seed" "seed" "$T/bad/f.html" --collector greedy --seed=-4 --out "$T/bad/f.html"
refused "truncated checkpoint" "truncated.pt" "$T/bad/g.html" --collector "$T/bad/truncated.pt" \
  --out "$T/bad/g.html"
refused "bad input keeps the old file" "nosuchpolicy" "" --collector nosuchpolicy --out "$T/bad/keep.html"
[ "$(cat "$T/bad/keep.html")" = "keep me" ] || fail "a refused replay changed an existing file"
leftover=$(ls -A "$T/bad" | grep -v -e '^truncated\.pt$' -e '^truncated\.json$' -e '^keep\.html$')
[ -z "$leftover" ] || fail "refused replays left files: $leftover"
"$BIN" replay --help >"$T/o" 2>&1 || fail "replay --help exited $?"
grep -q "#t=SECONDS" "$T/o" || fail "replay --help does not explain the URL fragment"
echo "replay: OK"
