#!/usr/bin/env python3
"""Kill-and-resume harness for `train`, `league` and `tune` (issue #9).

For each command: one uninterrupted reference run, then the same run (same seed and flags)
killed with SIGKILL at seeded random times and continued with --resume until it finishes.
The finished run must equal the reference: checkpoint bytes, every log and state file
(modulo the wall-clock columns), with no record lost or duplicated.

    python3 tests/cli/kill_resume.py UAVARENA_BINARY [--seed N] [--kills train=8,league=8,tune=6]

A kill can land before the first checkpoint, when there is nothing to resume yet; the
harness then does what the CLI's message tells a user (train: --resume, which starts it again
in the same directory; league and tune: start again in the same directory) and counts it as
a restart.
Prints one summary line per command and a total; exit code 0 when every run matched.
"""
import argparse
import csv
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

# Tiny budgets: each uninterrupted run takes a few seconds on one core.
# The small world of the train and tune runs, and the small network and replay of every run.
SMALL_WORLD = [
    "--world.size_m=300", "--world.deadline_s=60", "--world.departure_size_m=50",
    "--world.landing_size_m=50", "--traffic.count=1", "--iot.count=2", "--iot.edge_margin_m=20",
]
SMALL_TRAINING = [
    "--train.worlds=4", "--train.hidden=16", "--d3qn.learning_starts=100",
    "--d3qn.batch_size=16", "--d3qn.replay_capacity=2000",
]
# train: 3000 learner steps in 12 segments (checkpoints), an evaluation every other one.
TRAIN = [
    "train", "--seed", "5", *SMALL_WORLD, *SMALL_TRAINING, "--train.total_steps=3000",
    "--train.checkpoint_every=250", "--train.eval_every=500", "--train.eval_episodes=4",
    "--d3qn.target_update_interval=50", "--d3qn.epsilon_decay_steps=1500",
    # Also through the resume paths of demonstrations, device-count randomisation,
    # n-step returns and prioritised replay.
    "--train.demo_policy=auto", "--train.demo_steps=800", "--train.iot_counts=1,2",
    "--d3qn.n_step=3", "--d3qn.prioritized=true",
]
LEAGUE = [
    "league", "--seed", "3",
    "--world.size_m=400", "--world.deadline_s=80", "--traffic.count=2", "--iot.count=3",
    "--obs.max_devices=4", "--jammer.start_min_distance_m=150", "--jammer.flight_time_s=80",
    *SMALL_TRAINING, "--train.checkpoint_every=200", "--d3qn.target_update_interval=50",
    "--league.generations=2", "--league.collector_steps=800", "--league.jammer_steps=600",
    "--league.eval_episodes=8", "--league.eval_worlds=4",
]
TUNE = [
    "tune", "--seed", "3", *SMALL_WORLD, *SMALL_TRAINING, "--tune.train_seeds=2",
    "--tune.budget_steps=400", "--tune.eval_episodes=4",
    "--tune.params=reward.data:1:20:10", "--tune.max_evals=5",
]


def read(path):
    with open(path, "rb") as f:
        return f.read()


def csv_without(path, columns):
    """The CSV text with the named columns removed (wall-clock columns)."""
    rows = list(csv.reader(io.StringIO(read(path).decode())))
    if not rows:
        return []
    drop = [i for i, name in enumerate(rows[0]) if name in columns]
    return [[v for i, v in enumerate(r) if i not in drop] for r in rows]


def check_ids(path, column, failures):
    """Records of a log are numbered 0, 1, 2, ... with none lost or repeated."""
    rows = list(csv.DictReader(io.StringIO(read(path).decode())))
    ids = [int(float(r[column])) for r in rows]
    if ids != list(range(len(ids))):
        failures.append(f"{path}: record ids are not 0..{len(ids) - 1} in order: {ids[:20]}...")


def summary_without_wall(path):
    j = json.loads(read(path))
    for key in ("wall_s", "time_breakdown_s"):
        j.pop(key, None)
    return j


def same_file(ref, run, name):
    """Equal bytes; for a checkpoint sidecar, equal but for its provenance's command line,
    which names the run's own directory (and --resume when a run restarted before its first
    checkpoint), with the other paths of the provenance read relative to the run directory."""
    a, b = read(f"{ref}/{name}"), read(f"{run}/{name}")
    if a == b or not name.endswith(".json") or name.endswith("manifest.json"):
        return a == b
    ja = json.loads(a.decode().replace(ref, run))
    jb = json.loads(b.decode())
    if "provenance" not in jb or not jb["provenance"].get("command_line"):
        return False
    for j in (ja, jb):
        j.get("provenance", {}).pop("command_line", None)
    return ja == jb


def compare_train(ref, run, failures):
    for name in ("policy.pt", "policy.json", "train.csv", "config.ini"):
        if not same_file(ref, run, name):
            failures.append(f"train: {name} differs from the uninterrupted run")
    if csv_without(f"{ref}/eval.csv", {"wall_s"}) != csv_without(f"{run}/eval.csv", {"wall_s"}):
        failures.append("train: eval.csv (without wall_s) differs")
    if summary_without_wall(f"{ref}/summary.json") != summary_without_wall(f"{run}/summary.json"):
        failures.append("train: summary.json (without wall-clock fields) differs")
    check_ids(f"{run}/train.csv", "episode", failures)


def compare_league(ref, run, failures):
    names = ["manifest.json", "payoff.csv"]
    names += [f"meta/{f}" for f in sorted(os.listdir(f"{ref}/meta"))]
    names += [f"policies/{f}" for f in sorted(os.listdir(f"{ref}/policies"))
              if f.endswith(".pt") or f.endswith(".json")]
    for d in sorted(os.listdir(f"{ref}/policies")):
        if d.endswith(".run"):
            names += [f"policies/{d}/{f}" for f in ("policy.pt", "policy.json", "train.csv")]
    for name in names:
        if not os.path.exists(f"{run}/{name}"):
            failures.append(f"league: {name} is missing")
        elif not same_file(ref, run, name):
            failures.append(f"league: {name} differs from the uninterrupted run")
    extra = set(os.listdir(f"{run}/meta")) - set(os.listdir(f"{ref}/meta"))
    if extra:
        failures.append(f"league: extra files in meta/: {sorted(extra)}")
    for d in sorted(os.listdir(f"{run}/policies")):
        if d.endswith(".run"):
            check_ids(f"{run}/policies/{d}/train.csv", "episode", failures)


def compare_tune(ref, run, failures):
    if csv_without(f"{ref}/evals.csv", {"wall_s"}) != csv_without(f"{run}/evals.csv", {"wall_s"}):
        failures.append("tune: evals.csv (without wall_s) differs from the uninterrupted run")
    if read(f"{ref}/best.ini") != read(f"{run}/best.ini"):
        failures.append("tune: best.ini differs")
    check_ids(f"{run}/evals.csv", "id", failures)
    left = [f for f in os.listdir(run) if f.startswith("eval_")]
    if left:
        failures.append(f"tune: training directories left behind: {left}")


def has_resume_state(command, out):
    if command == "train":
        return os.path.exists(f"{out}/resume.bin")
    if command == "league":
        return os.path.exists(f"{out}/manifest.json")
    return os.path.exists(f"{out}/evals.csv")


def run(binary, args, out, timeout=300):
    p = subprocess.run([binary] + args + ["--out", out], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, timeout=timeout)
    return p.returncode, p.stderr.decode(errors="replace")


def killed_run(binary, command, args, out, kills, window_s, rng, failures):
    """Runs to completion, killing each attempt with SIGKILL at a random time until `kills`
    kills are done (an attempt that finishes first ends the run). Returns (kills, restarts)."""
    done = restarts = 0
    while True:
        resume = has_resume_state(command, out)
        if not resume and done > 0:
            restarts += 1
        restart = False
        if not resume and command == "train" and os.path.exists(f"{out}/train.csv"):
            # A run that never reached a checkpoint: refused without --resume (nothing is
            # overwritten silently), started again in the same directory with it.
            code, err = run(binary, args, out)
            if code != 2 or "never reached a checkpoint" not in err:
                failures.append(f"train: a run killed before its first checkpoint was not refused "
                                f"with exit 2 (exit {code}): {err[-300:]}")
                return done, restarts
            restart = True
        argv = [binary] + args + ["--out", out] + (["--resume"] if resume or restart else [])
        p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if done < kills:
            # Somewhere in the run (the first third is mostly process start-up).
            delay = rng.uniform(0.35, 1.0) * window_s
            try:
                p.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                p.send_signal(signal.SIGKILL)
                p.wait()
                p.stderr.close()
                done += 1
                continue
        _, err = p.communicate(timeout=300)
        if p.returncode != 0:
            failures.append(f"{command}: {'resumed' if resume else 'fresh'} run failed with exit "
                            f"{p.returncode}: {err.decode(errors='replace')[-600:]}")
        return done, restarts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("--seed", type=int, default=20261213)
    ap.add_argument("--kills", default="train=8,league=8,tune=6")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    opts = ap.parse_args()
    kills = {k: int(v) for k, v in (item.split("=") for item in opts.kills.split(","))}
    rng = random.Random(opts.seed)
    tmp = tempfile.mkdtemp(prefix="uavarena_kill_resume.")
    failures, total_kills, total_restarts = [], 0, 0
    start = time.time()
    try:
        for command, args, compare in (("train", TRAIN, compare_train),
                                       ("league", LEAGUE, compare_league),
                                       ("tune", TUNE, compare_tune)):
            if kills.get(command, 0) <= 0:
                continue
            ref = f"{tmp}/{command}_ref"
            t0 = time.time()
            code, err = run(opts.binary, args, ref)
            ref_s = time.time() - t0
            if code != 0:
                failures.append(f"{command}: reference run failed (exit {code}): {err[-600:]}")
                continue
            # Killed runs, each compared with the reference, until the quota of kills is met
            # (a run whose last attempt finishes before its kill time ends with fewer).
            t0 = time.time()
            before = len(failures)
            n = restarts = cycles = 0
            max_cycles = max(20, 3 * kills[command])
            while n < kills[command] and len(failures) == before and cycles < max_cycles:
                out = f"{tmp}/{command}_killed_{cycles}"
                k, r = killed_run(opts.binary, command, args, out, kills[command] - n, ref_s, rng,
                                  failures)
                if len(failures) == before:
                    compare(ref, out, failures)
                n += k
                restarts += r
                cycles += 1
            killed_s = time.time() - t0
            if n < kills[command] and len(failures) == before:
                failures.append(f"{command}: only {n} of {kills[command]} kills in {cycles} runs")
            total_kills += n
            total_restarts += restarts
            status = "ok" if len(failures) == before else "FAILED"
            print(f"kill_resume: {command}: {n} kills in {cycles} killed runs ({restarts} before "
                  f"any checkpoint), reference {ref_s:.1f} s, killed runs {killed_s:.1f} s: "
                  f"{status}", flush=True)
    finally:
        if opts.keep:
            print(f"kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"kill_resume: {total_kills} kills survived in total ({total_restarts} before any "
          f"checkpoint), {time.time() - start:.1f} s, seed {opts.seed}")
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
