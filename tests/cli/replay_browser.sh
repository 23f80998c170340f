#!/bin/bash
# The replay page in a real browser: Debian's headless Chromium (scripts/setup.sh installs it;
# without it this test fails) loads the pages from file:// with every host name unresolvable,
# so that the page works with the network off. For a jammed episode (the jammer-aware
# collector against models/jammer.pt) and a swarm:
#   - the page runs without an error (none in its DOM marker, no console message at all) and
#     requests nothing (Chromium's net log);
#   - opened with #end it shows the last frame, whose time, DR and outcome equal the episode's
#     and eval's (`eval --episodes 1 --json` with the same seed, players and keys), for a
#     failed mission (hover: DR n/a) too;
#   - opened with #t=SECONDS it shows that moment;
#   - the swarm's collectors each have their own colour;
#   - a screenshot of each is written to BUILD/test-output/replay_browser/.
#   bash tests/cli/replay_browser.sh UAVARENA_BINARY SOURCE_DIR
set -u

BIN=${1:?usage: replay_browser.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: replay_browser.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=replay_browser
source "$(dirname "$0")/../lib/common.bash"
cd "$SRC" || fail "no source dir $SRC"
CHROMIUM=${UAVARENA_CHROMIUM:-/usr/bin/chromium}
[ -x "$CHROMIUM" ] || fail "$CHROMIUM not found: scripts/setup.sh installs Debian's chromium"
OUT=$(cd "$(dirname "$BIN")" && pwd)/test-output/replay_browser
mkdir -p "$OUT" || fail "cannot create $OUT"

JAM=(--collector models/collector_jammer_aware.pt --jammer models/jammer.pt
  --scenario.name=jammer --seed 5)
SWARM=(--config configs/swarm.ini --collector models/collector_swarm.pt --seed 2)
run jam_page replay "${JAM[@]}" --out "$T/jam.html"
run jam_eval eval "${JAM[@]}" --episodes 1 --json
run swarm_page replay "${SWARM[@]}" --out "$T/swarm.html" --title '</script><i>swarm'
run swarm_eval eval "${SWARM[@]}" --episodes 1 --json
HOVER=(--collector hover --seed 3)  # a failed mission: eval's DR is undefined (n/a)
run hover_page replay "${HOVER[@]}" --out "$T/hover.html"
run hover_eval eval "${HOVER[@]}" --episodes 1 --json

# browse NAME URL ARGS...: one headless Chromium run with a fresh profile and no network
# (every host resolves to nothing; no background, sync or update traffic); its stdout goes to
# $T/NAME.dom and its log (with the page's console messages) to $T/NAME.log.
browse() {
  local name=$1 url=$2
  shift 2
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-default-apps --disable-extensions --hide-scrollbars \
    --host-resolver-rules="MAP * ~NOTFOUND" --proxy-server="http://127.0.0.1:9" \
    --user-data-dir="$T/profile_$name" --enable-logging=stderr --v=0 \
    "$@" "$url" >"$T/$name.dom" 2>"$T/$name.log" ||
    fail "chromium ($name) exited $?: $(tail -c 1500 "$T/$name.log")"
  # Chromium logs every console message of the page (log, warning, error) as CONSOLE.
  if grep -E "CONSOLE|Uncaught" "$T/$name.log" >"$T/$name.console"; then
    fail "$name: the page wrote to the console: $(head -c 1500 "$T/$name.console")"
  fi
}

browse jam_end "file://$T/jam.html#end" --dump-dom --log-net-log="$T/jam_end.netlog.json"
browse jam_t10 "file://$T/jam.html#t=10" --dump-dom
browse swarm_end "file://$T/swarm.html#end" --dump-dom
browse hover_end "file://$T/hover.html#end" --dump-dom
browse jam_shot "file://$T/jam.html#t=60" --window-size=1180,760 --screenshot="$OUT/jammer.png"
browse swarm_shot "file://$T/swarm.html#t=60" --window-size=1180,760 --screenshot="$OUT/swarm.png"

python3 - "$T" "$OUT" <<'EOF' || fail "the pages in the browser disagree with eval"
import html.parser, json, re, sys
T, OUT = sys.argv[1], sys.argv[2]

class Dom(html.parser.HTMLParser):
    """Text and attributes of every element with an id, and the root's attributes."""
    def __init__(self):
        super().__init__()
        self.ids, self.root, self.stack, self.swatches = {}, {}, [], []
    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "html":
            self.root = attrs
        if tag == "span" and "swatch" in (attrs.get("class") or "") and any(
                i == "agents" for i, _ in self.stack):
            self.swatches.append(attrs.get("style"))
        if tag in ("br", "meta", "input"):
            return
        self.stack.append((attrs.get("id"), attrs))
        if attrs.get("id"):
            self.ids[attrs["id"]] = {"attrs": attrs, "text": ""}
    def handle_endtag(self, tag):
        if tag not in ("br", "meta", "input") and self.stack:
            self.stack.pop()
    def handle_data(self, data):
        for i, _ in self.stack:
            if i:
                self.ids[i]["text"] += data

def load(name):
    dom = Dom()
    dom.feed(open(f"{T}/{name}.dom").read())
    root = dom.root
    assert "data-errors" not in root, f"{name}: errors: {dom.ids.get('errors')}"
    assert not dom.ids["errors"]["text"].strip(), f"{name}: errors: {dom.ids['errors']['text']}"
    assert root.get("data-ready") == "1", f"{name}: the page's script did not finish"
    return dom

def embedded(name):
    page = open(f"{T}/{name}.html").read()
    m = re.search(r'<script id="episode" type="application/json">(.*?)</script>', page, re.S)
    return json.loads(m.group(1))

def expected_outcome(ev):
    if ev["sr"] == 1.0:
        return "success"
    why = [w for w, key in [("collision", "cr"), ("obstacle / left the area", "obstacle_rate"),
                            ("deadline missed", "timeout_rate")] if ev[key] == 1.0]
    return "failure (" + (", ".join(why) if why else "no arrival") + ")"

def check_end(name, page_name):
    dom, data = load(name), embedded(page_name)
    ev = json.load(open(f"{T}/{page_name}_eval.out"))
    steps = data["outcome"]["steps"]
    text = lambda i: dom.ids[i]["text"].strip()
    assert dom.root["data-frame"] == str(steps), (name, dom.root["data-frame"], steps)
    assert text("time") == f"{steps * data['scenario']['step_s']:.1f} s", (name, text("time"))
    assert text("outcome") == expected_outcome(ev), (name, text("outcome"), ev)
    if ev["dr"] is None:
        assert text("outcome-dr") == "n/a", (name, text("outcome-dr"))
        assert dom.ids["outcome-dr"]["attrs"]["data-value"] == "null"
    else:
        assert text("outcome-dr") == f"{ev['dr']:.4f}", (name, text("outcome-dr"), ev["dr"])
        assert float(dom.ids["outcome-dr"]["attrs"]["data-value"]) == ev["dr"], name
    # DR so far, on the last frame: the share of the data collected in the episode.
    share = float(dom.ids["dr"]["attrs"]["data-value"])
    assert share == data["outcome"]["data_rate"], (name, share, data["outcome"])
    assert text("dr") == f"{share:.4f}", (name, text("dr"))
    return dom, data, ev

jam, data, ev = check_end("jam_end", "jam")
# The page asks the network for nothing: no request made on its behalf (its network isolation
# key is the file:// page's) in Chromium's net log; Chromium's own update checks are not its.
log = json.load(open(f"{T}/jam_end.netlog.json"))
start_job = log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
asked = [e["params"]["url"] for e in log["events"] if e["type"] == start_job
         and "file://" in e["params"].get("network_isolation_key", "")]
assert not asked, f"the page requested {asked}"
t10 = load("jam_t10")
assert t10.root["data-frame"] == "10" and t10.ids["time"]["text"].strip() == "10.0 s", \
    (t10.root.get("data-frame"), t10.ids["time"]["text"])
swarm, data, ev = check_end("swarm_end", "swarm")
assert len(swarm.swatches) == 2 and len(set(swarm.swatches)) == 2, \
    f"the swarm's two collectors do not have a colour each: {swarm.swatches}"
assert swarm.ids["title"]["text"] == "</script><i>swarm", swarm.ids["title"]["text"]
hover, data, ev = check_end("hover_end", "hover")
assert ev["sr"] == 0 and hover.ids["outcome-dr"]["text"].strip() == "n/a", ev
for shot in ("jammer.png", "swarm.png"):
    png = open(f"{OUT}/{shot}", "rb").read()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000, f"{shot}: {len(png)} bytes"
print("jammed episode:", jam.ids["outcome"]["text"], "DR", jam.ids["outcome-dr"]["text"])
EOF
echo "replay_browser: OK (screenshots in $OUT)"
