#!/bin/bash
# The command conventions of README's "Conventions" section, one case per point of issue 22:
#   1. a run's saved config.ini is accepted by --config of train (to repeat the run) and of
#      the other commands (they skip the keys they do not take; an unknown key still fails);
#   2. a failed start is no dead end: a league with a bad generation-0 member writes nothing;
#      train --resume starts again a run stopped before its first checkpoint; SIGTERM and
#      SIGINT write a checkpoint, exit with 128 + the signal, and --resume goes on from it;
#   3. train --resume reads its configuration from the run directory;
#  13. a league's trainings (jammers too) have a held-out final evaluation;
#  14. league --resume of a finished league says so; numbers are written short (0.05);
#  15. figures: trajectory start/end markers and area legend, no NashConv line under the Nash
#      solver, legends below the plots, training curves without stairs;
#   8. undefined metrics (DR and APL without a successful mission) are null in JSON, n/a in text;
#   9. --help shows each key's default; --print-config prints the resolved configuration as an
#      INI that --config accepts (and that resolves to itself);
#  10. eval --json says what was evaluated (provenance);
#  12. keys a checkpoint fixes are refused when a command asks for another value;
#  11. h2h --out DIR is refused before any episode runs; trajectory creates its directory and
#      refuses a directory as its prefix;
#   6. a jammer given means the jammer scenario (simulate, eval, trajectory, train, impact);
#      a jammer with another scenario.name is an error naming it;
#   7. one list syntax (',' between players, ':' weights, '+' inside a mixture of a list);
#      --json on every command that prints results (pretty, with provenance); 1000 episodes
#      by default everywhere;
#   several --config files apply in order (tests/cli/tune_impact.sh).
#   bash tests/cli/conventions.sh UAVARENA_BINARY SOURCE_DIR
set -u
BIN=${1:?usage: conventions.sh UAVARENA_BINARY SOURCE_DIR}
SRC=${2:?usage: conventions.sh UAVARENA_BINARY SOURCE_DIR}
TEST_NAME=conventions
source "$(dirname "$0")/../lib/common.bash"

TINY=(--world.size_m=300 --world.deadline_s=60 --world.departure_size_m=50 --world.landing_size_m=50
      --traffic.count=1 --iot.count=2 --iot.edge_margin_m=20 --train.worlds=4 --train.hidden=16
      --d3qn.learning_starts=100 --d3qn.batch_size=16 --d3qn.replay_capacity=2000
      --train.checkpoint_every=200 --train.eval_every=200 --train.eval_episodes=2
      --d3qn.epsilon_decay_steps=300)  # a schedule that does not move with the budget

"$BIN" train "${TINY[@]}" --train.iot_counts=2,3 --train.total_steps=400 --seed 9 --out "$T/a" >"$T/o" 2>"$T/e" ||
  fail "tiny training failed: $(tail -c 600 "$T/e")"

# 1. The saved configuration repeats the run, byte for byte.
"$BIN" train --config "$T/a/config.ini" --out "$T/b" >"$T/o" 2>"$T/e" ||
  fail "train --config RUN/config.ini failed: $(tail -c 600 "$T/e")"
cmp -s "$T/a/config.ini" "$T/b/config.ini" || fail "the repeated run has another config.ini"
cmp -s "$T/a/policy.pt" "$T/b/policy.pt" || fail "the repeated run has other weights"
# ... and other commands take it (eval skips the training keys).
"$BIN" eval --config "$T/a/config.ini" --collector "$T/a/policy.pt" --episodes 2 --json >"$T/o" 2>"$T/e" ||
  fail "eval --config RUN/config.ini failed: $(tail -c 600 "$T/e")"
printf '[train]\ntotl_steps = 5\n' >"$T/typo.ini"
"$BIN" eval --config "$T/typo.ini" --collector greedy --episodes 2 >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "an unknown key in a config file: exit code not 2"
grep -q "train.totl_steps" "$T/e" || fail "an unknown key: the message does not name it: $(cat "$T/e")"

# 2. No dead ends. A league whose generation 0 cannot load fails before writing anything.
"$BIN" league --league.initial_collector="$SRC/models/jammer.pt" --league.generations=1 --out "$T/lg" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "league with a jammer as initial collector: exit code not 2"
grep -q "league.initial_collector" "$T/e" || fail "league with a bad initial member: the message does not name the key: $(cat "$T/e")"
[ ! -e "$T/lg/manifest.json" ] || fail "league with a bad initial member wrote manifest.json"
# A run stopped before its first checkpoint (its logs and config.ini, no resume.bin):
# refused without --resume, started again with it, to the uninterrupted result.
cp -r "$T/a" "$T/stopped"
rm -rf "$T/stopped/resume.bin" "$T/stopped/resume.replay" "$T/stopped/policy.pt" "$T/stopped/policy.json"
"$BIN" train --config "$T/stopped/config.ini" --out "$T/stopped" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "a run without a checkpoint, started without --resume: exit code not 2"
grep -q "never reached a checkpoint" "$T/e" || fail "the refusal does not say why: $(cat "$T/e")"
"$BIN" train --resume --out "$T/stopped" >"$T/o" 2>"$T/e" ||
  fail "train --resume of a run without a checkpoint failed: $(tail -c 600 "$T/e")"
cmp -s "$T/a/policy.pt" "$T/stopped/policy.pt" || fail "the restarted run has other weights than the run it repeats"

# SIGTERM and SIGINT write a checkpoint and exit with 128 + the signal; --resume goes on from
# there. The hook raises the signal in the process at a known step (before the first periodic
# checkpoint), so the stop is reproducible: two stopped and resumed runs are identical.
for sig in TERM INT; do
  for run in 1 2; do
    UAVARENA_TEST_SIGNAL=$sig:150 "$BIN" train "${TINY[@]}" --train.total_steps=400 --seed 9 \
      --out "$T/sig_${sig}_$run" >"$T/o" 2>"$T/e"
    code=$?
    want=$([ $sig = TERM ] && echo 143 || echo 130)
    [ $code -eq "$want" ] || fail "SIG$sig during a training: exit code $code, not $want: $(tail -c 600 "$T/e")"
    grep -q "stopped by SIG$sig at learner step" "$T/e" || fail "SIG$sig: the message does not say so: $(cat "$T/e")"
    [ -s "$T/sig_${sig}_$run/resume.bin" ] && [ -s "$T/sig_${sig}_$run/policy.pt" ] ||
      fail "SIG$sig before the first checkpoint wrote no checkpoint"
    [ ! -e "$T/sig_${sig}_$run/summary.json" ] || fail "SIG$sig: a stopped run wrote summary.json"
    "$BIN" train --resume --out "$T/sig_${sig}_$run" >"$T/o" 2>"$T/e" ||
      fail "train --resume after SIG$sig failed: $(tail -c 600 "$T/e")"
    grep -q '"steps": 400' "$T/sig_${sig}_$run/summary.json" || fail "the run resumed after SIG$sig did not finish"
  done
  cmp -s "$T/sig_${sig}_1/policy.pt" "$T/sig_${sig}_2/policy.pt" ||
    fail "two runs stopped by SIG$sig at the same step and resumed have other weights"
done

# 14. A finished league, resumed, says that it is finished.
LG=(--seed 3 --world.size_m=400 --world.deadline_s=80 --traffic.count=2 --iot.count=3 --obs.max_devices=4
    --jammer.start_min_distance_m=150 --jammer.flight_time_s=80 --train.worlds=4 --train.hidden=16
    --train.checkpoint_every=200 --d3qn.learning_starts=100 --d3qn.replay_capacity=2000 --d3qn.batch_size=16
    --league.generations=1 --league.collector_steps=400 --league.jammer_steps=400 --league.eval_episodes=4
    --league.eval_worlds=4)
"$BIN" league "${LG[@]}" --out "$T/league" >"$T/o" 2>"$T/league.err" || fail "tiny league failed: $(tail -c 600 "$T/league.err")"
"$BIN" league --resume --out "$T/league" >"$T/o" 2>"$T/e" || fail "league --resume of a finished league failed: $(tail -c 600 "$T/e")"
grep -q "the league is finished" "$T/e" || fail "league --resume of a finished league does not say so: $(cat "$T/e")"

# 3. train --resume without repeating the options: the run's config.ini supplies them; a
# larger budget is the one change allowed, and a changed key is refused naming it.
"$BIN" train --resume --out "$T/a" --train.total_steps=600 >"$T/o" 2>"$T/e" ||
  fail "train --resume with only --out failed: $(tail -c 600 "$T/e")"
grep -q "^total_steps = 600" "$T/a/config.ini" || fail "the resumed run did not take the new budget"
"$BIN" train "${TINY[@]}" --train.iot_counts=2,3 --train.total_steps=600 --seed 9 --out "$T/c" >"$T/o" 2>"$T/e" ||
  fail "the uninterrupted 600-step run failed: $(tail -c 600 "$T/e")"
cmp -s "$T/a/policy.pt" "$T/c/policy.pt" || fail "resumed with only --out, the weights differ from the uninterrupted run"
"$BIN" train --resume --out "$T/a" --train.total_steps=800 --train.iot_counts=3 >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "resume with another train.iot_counts: exit code not 2"
grep -q "iot_counts" "$T/e" || fail "resume with another key: the message does not name it: $(cat "$T/e")"

# 6. A jammer given means the jammer scenario.
"$BIN" simulate --jammer chase --episodes 4 >"$T/sim.txt" 2>"$T/e" || fail "simulate --jammer chase failed: $(cat "$T/e")"
grep -q "^scenario jammer" "$T/sim.txt" || fail "simulate --jammer chase did not play the jammer scenario: $(head -3 "$T/sim.txt")"
"$BIN" simulate --episodes 4 >"$T/sim0.txt" 2>"$T/e" || fail "plain simulate failed"
grep -q "^scenario single" "$T/sim0.txt" || fail "simulate without a jammer left the single scenario: $(head -3 "$T/sim0.txt")"
"$BIN" eval --collector greedy --jammer chase --episodes 4 --json >"$T/o" 2>"$T/e" ||
  fail "eval --jammer chase without scenario.name failed: $(cat "$T/e")"
"$BIN" impact --collectors greedy --jammers none,chase --episodes 2 >"$T/o" 2>"$T/e" ||
  fail "impact without scenario.name failed: $(cat "$T/e")"
"$BIN" trajectory --collector greedy --jammer chase --out "$T/traj/one" >"$T/o" 2>"$T/e" ||
  fail "trajectory --jammer chase failed: $(cat "$T/e")"
[ "$(grep -c . "$T/traj/one_jammer.dat" 2>/dev/null || echo 0)" -gt 1 ] ||
  fail "trajectory --jammer chase drew no jammer track: $(ls "$T/traj")"
"$BIN" train "${TINY[@]}" --role jammer --collector greedy --train.total_steps=200 --out "$T/jam" >"$T/o" 2>"$T/e" ||
  fail "train --role jammer without scenario.name failed: $(tail -c 600 "$T/e")"
for cmd in "simulate --jammer chase --episodes 2" "eval --collector greedy --jammer chase --episodes 2" \
  "trajectory --jammer chase --out $T/t2/x"; do
  "$BIN" $cmd --scenario.name=single >"$T/o" 2>"$T/e"
  [ $? -eq 2 ] || fail "$cmd with scenario.name=single: exit code not 2"
  grep -q "scenario.name" "$T/e" || fail "$cmd with scenario.name=single: the message does not name the key: $(cat "$T/e")"
done

# 7. One list syntax: ',' between players, ':' for a weight, '+' inside a mixture of a list;
# ';' is refused (it was impact's separator), a weight outside a mixture too. Every command
# that prints results takes --json: pretty, with a provenance object. The same default
# episode count (1000) everywhere.
SMALL=(--world.size_m=400 --world.deadline_s=80 --iot.count=3 --traffic.count=1)
for cmd in impact h2h; do
  "$BIN" $cmd "${SMALL[@]}" --collectors "greedy;hover" --jammers none --episodes 2 >"$T/o" 2>"$T/e"
  [ $? -eq 2 ] || fail "$cmd with ';' between players: exit code not 2"
  grep -q "separate players with ','" "$T/e" || fail "$cmd with ';': the message does not say what to use: $(cat "$T/e")"
  "$BIN" $cmd "${SMALL[@]}" --collectors greedy --jammers chase:0.5,guard:0.5 --episodes 2 >"$T/o" 2>"$T/e"
  [ $? -eq 2 ] || fail "$cmd with a weight outside a mixture: exit code not 2"
  "$BIN" $cmd "${SMALL[@]}" --collectors greedy,hover --jammers none,chase:0.5+guard:0.5 --episodes 6 --json \
    >"$T/$cmd.json" 2>"$T/e" || fail "$cmd with a '+' mixture failed: $(cat "$T/e")"
  python3 - "$T/$cmd.json" "$cmd" <<'PY' || fail "$cmd --json is not the documented shape"
import json, sys
text = open(sys.argv[1]).read()
j = json.loads(text)
assert text.startswith("{\n  "), "not pretty-printed"
p = j["provenance"]
assert p["command"] == sys.argv[2] and p["episodes"] == 6 and p["binary"].startswith("uavarena"), p
assert p["collectors"] == ["greedy", "hover"] and p["jammers"] == ["none", "chase:0.5+guard:0.5"], p
if sys.argv[2] == "h2h":
    assert len(j["mean"]) == 2 and len(j["mean"][0]) == 2 and j["mean"][1][0] == 0.0, j["mean"]
else:
    assert [(c["collector"], c["jammer"]) for c in j["cells"]] == [
        ("greedy", "none"), ("greedy", "chase:0.5+guard:0.5"),
        ("hover", "none"), ("hover", "chase:0.5+guard:0.5")], j["cells"]
    assert j["cells"][2]["sr"] == 0.0 and j["cells"][0]["episodes"] == 6
PY
done
# The same text names a mixture in a one-player option ('+' or ',').
"$BIN" eval "${SMALL[@]}" --collector greedy --jammer chase:0.5+guard:0.5 --episodes 6 --json >"$T/plus.json" 2>"$T/e" ||
  fail "eval --jammer A:w+B:w failed: $(cat "$T/e")"
"$BIN" eval "${SMALL[@]}" --collector greedy --jammer chase:0.5,guard:0.5 --episodes 6 --json >"$T/comma.json" 2>"$T/e" ||
  fail "eval --jammer A:w,B:w failed: $(cat "$T/e")"
python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a['score']==b['score'], (a['score'], b['score'])" \
  "$T/plus.json" "$T/comma.json" || fail "the two spellings of one mixture give other results"
"$BIN" bench --quick --skip-players --repeats 1 --json >"$T/bench.json" 2>"$T/e" || fail "bench --json failed: $(cat "$T/e")"
python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['provenance']; assert p['command']=='bench', p" "$T/bench.json" ||
  fail "bench --json has no provenance"
for cmd in simulate eval h2h impact exploit; do
  "$BIN" $cmd --help 2>&1 | tr -s ' \n' '  ' | grep -q "episodes[^(]*(default 1000)" || fail "$cmd --help: episodes do not default to 1000"
done
"$BIN" simulate "${SMALL[@]}" --json >"$T/sim.json" 2>"$T/e" || fail "simulate --json failed: $(cat "$T/e")"
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['provenance']['episodes']==1000" "$T/sim.json" ||
  fail "simulate did not run 1000 episodes by default"

# 12. Keys a checkpoint fixes (its observation layout, its action set) are refused when a
# command asks for another value, naming the key; the checkpoint's own value, or a key it
# does not fix, is accepted.
V5="$SRC/models/collector_single.pt"
for bad in --obs.max_devices=20 --collector.max_speed_mps=40; do
  for cmd in "eval --collector $V5" "h2h --collectors $V5 --jammers none" "impact --collectors $V5 --jammers none"; do
    "$BIN" $cmd "$bad" --episodes 2 >"$T/o" 2>"$T/e"
    [ $? -eq 2 ] || fail "$cmd $bad: exit code not 2"
    key=$(echo "${bad#--}" | cut -d= -f1)
    grep -q "config key '$key'" "$T/e" || fail "$cmd $bad: the message does not name the key: $(cat "$T/e")"
  done
done
"$BIN" eval --collector "$V5" --collector.max_speed_mps=20 --obs.max_devices=40 --traffic.count=3 --episodes 2 >"$T/o" 2>"$T/e" ||
  fail "eval of a checkpoint with its own values of the keys it fixes failed: $(cat "$T/e")"

# 13. A league's trainings have a held-out evaluation (final_eval, shown by report --run).
python3 - "$T/league/policies/j1.run/summary.json" <<'PY' || fail "the league's jammer training has no held-out evaluation"
import json, sys
e = json.load(open(sys.argv[1]))["final_eval"]
assert e is not None and e["episodes"] == 4 and 0 <= e["score"] <= 1, e
PY
"$BIN" report --run "$T/league/policies/j1.run" --out "$T/j1report" >"$T/o" 2>"$T/e" || fail "report --run of a league jammer failed: $(cat "$T/e")"
grep -q "final_eval is null" "$T/j1report/report.md" && fail "report --run of a league jammer: final_eval is null"

# 14. Numbers are written short: a saved config.ini has 0.05, not 0.050000000000000003.
grep -q "^epsilon_end = 0.05$" "$T/a/config.ini" || fail "config.ini does not write epsilon_end = 0.05: $(grep epsilon_end "$T/a/config.ini")"
grep -q "00000000000" "$T/a/config.ini" && fail "config.ini writes numbers in full: $(grep 00000000000 "$T/a/config.ini" | head -3)"

# 15. Figures: a trajectory marks start and end and explains the two squares; the league's
# meta-game under the Nash solver has no NashConv line (0 by construction); legends sit below
# the plots; training curves are drawn against each window's mean step (no stairs).
"$BIN" trajectory --collector greedy --jammer chase --out "$T/fig/ep" >"$T/o" 2>"$T/e" || fail "trajectory failed: $(cat "$T/e")"
for want in "title 'start'" "title 'end'" "title 'departure area'" "title 'landing area'"; do
  grep -q "$want" "$T/fig/ep.gp" || fail "the trajectory figure lacks $want"
done
grep -q "DR [0-9]\.[0-9][0-9][0-9]," "$T/fig/ep.gp" || fail "the trajectory title does not give DR to 3 places: $(grep title "$T/fig/ep.gp" | head -1)"
"$BIN" report --league "$T/league" --out "$T/lreport" >"$T/o" 2>"$T/e" || fail "report --league failed: $(cat "$T/e")"
grep -q "NashConv of the meta-strategies" "$T/lreport/meta_game.gp" && fail "the meta-game figure draws NashConv under the Nash solver"
grep -q "key outside below" "$T/lreport/meta_weights.gp" || fail "the meta-weights legend is not below the bars"
"$BIN" report --run "$T/a" --out "$T/areport" >"$T/o" 2>"$T/e" || fail "report --run failed: $(cat "$T/e")"
grep -q "key outside below" "$T/areport/eval_vs_steps.gp" || fail "the eval_vs_steps legend is not below the x label"
grep -q "the window's mean" "$T/areport/return.dat" || fail "the training curve is not drawn against the window's mean step"

# 9. Defaults in --help, and --print-config.
"$BIN" train --help 2>&1 | tr -s ' \n' '  ' >"$T/help.txt" || fail "train --help failed"
grep -q -- "--train.total_steps arg learner transitions to train for (default 200000)" "$T/help.txt" ||
  fail "train --help does not show the budget's default: $(grep -o -- '--train.total_steps.\{80\}' "$T/help.txt")"
grep -q -- "--iot.count arg number of IoT devices (default 20)" "$T/help.txt" || fail "train --help does not show a scenario key's default"
for cmd in "train" "eval --collector greedy" "simulate" "league" "tune --tune.params=reward.data:1:20:10"; do
  "$BIN" $cmd "${TINY[@]:0:7}" --seed 4 --print-config >"$T/p1.ini" 2>"$T/e" || fail "$cmd --print-config failed: $(cat "$T/e")"
  "$BIN" $cmd --config "$T/p1.ini" --print-config >"$T/p2.ini" 2>"$T/e" || fail "$cmd --config PRINTED failed: $(cat "$T/e")"
  cmp -s "$T/p1.ini" "$T/p2.ini" || fail "$cmd: the printed configuration does not resolve to itself: $(diff "$T/p1.ini" "$T/p2.ini" | head -c 600)"
  grep -q "^size_m = 300$" "$T/p1.ini" || fail "$cmd --print-config lost a key given: $(head -c 600 "$T/p1.ini")"
done
"$BIN" train "${TINY[@]}" --train.iot_counts=2,3 --train.total_steps=400 --seed 9 --print-config >"$T/a_printed.ini" 2>"$T/e" ||
  fail "train --print-config of run a failed"
cmp -s "$T/a_printed.ini" "$T/b/config.ini" || fail "train --print-config differs from the run's config.ini: $(diff "$T/a_printed.ini" "$T/b/config.ini" | head -c 600)"

# 10. Provenance: what was evaluated, with which binary, scenario and seed.
"$BIN" eval --collector greedy --jammer chase --episodes 3 --seed 5 --json >"$T/prov.json" 2>"$T/e" ||
  fail "eval --json failed: $(cat "$T/e")"
python3 - "$T/prov.json" <<'PY' || fail "eval --json lacks its provenance: $(cat "$T/prov.json")"
import json, sys
p = json.load(open(sys.argv[1]))["provenance"]
assert p["command"] == "eval" and p["collector"] == "greedy" and p["jammer"] == "chase", p
assert p["scenario"] == "jammer" and p["seed"] == 5 and p["episodes"] == 3, p
assert p["binary"].startswith("uavarena, source commit ") and len(p["scenario_config_fnv1a64"]) == 16, p
PY

# 11. Outputs: checked before the work, parent directories created.
mkdir -p "$T/adir"
"$BIN" h2h --collectors greedy --jammers chase --episodes 400 --out "$T/adir" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "h2h --out DIR: exit code not 2"
grep -q "is a directory" "$T/e" || fail "h2h --out DIR: the message does not say why: $(cat "$T/e")"
"$BIN" trajectory --collector greedy --out "$T/adir" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "trajectory --out DIR: exit code not 2"
"$BIN" trajectory --collector nosuchpolicy --out "$T/never/x" >"$T/o" 2>"$T/e"
[ $? -eq 2 ] || fail "trajectory with a bad collector: exit code not 2"
[ ! -e "$T/never" ] || fail "trajectory with a bad collector created its directory"

# 8. Undefined metrics: hover never lands, so DR and APL have no successful mission to average.
"$BIN" eval --collector hover --episodes 4 --json >"$T/hover.json" 2>"$T/e" || fail "eval hover failed: $(cat "$T/e")"
python3 - "$T/hover.json" <<'PY' || fail "eval --json gives certain numbers for undefined metrics: $(cat "$T/hover.json")"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["sr"] == 0, j["sr"]
for key in ("dr", "dr_ci", "apl", "apl_ci"):
    assert j[key] is None, (key, j[key])
assert j["score"] == 0 and j["cr"] is not None
PY
"$BIN" eval --collector hover --episodes 4 >"$T/hover.txt" 2>"$T/e" || fail "eval hover (text) failed"
grep -q "^DR   n/a" "$T/hover.txt" && grep -q "^APL  n/a" "$T/hover.txt" || fail "eval text shows numbers for undefined metrics: $(cat "$T/hover.txt")"
"$BIN" impact --collectors hover --jammers none --episodes 2 >"$T/hover.md" 2>"$T/e" || fail "impact hover failed: $(cat "$T/e")"
grep -q "| hover | none | .* | n/a | .* | n/a |" "$T/hover.md" || fail "impact shows numbers for undefined metrics: $(cat "$T/hover.md")"

echo "conventions: ok"
