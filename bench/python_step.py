"""Steps of 64 worlds from Python against the C++ figure vec64_1thread, side by side.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_step.py [--rounds 5]

Each round runs `uavarena bench --skip-players --repeats 5` (its vec64_1thread: 64 worlds of
the default scenario, random actions drawn in C++, one thread) and then the same stepping from
Python (VecEnv of the default config, 64 worlds, one thread, random actions drawn with NumPy
every step), once with copies (the default) and once with views (copy=False): 5 timed repeats
of 1000 steps each, after one untimed. Prints JSON: per figure the median over rounds of the
per-round medians, in env steps/s, and the ratios to the C++ figure.
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import uavarena


def python_rate(copy, repeats=5, steps=1000, worlds=64):
    env = uavarena.VecEnv(None, num_worlds=worlds, threads=1, copy=copy)
    env.reset(seed=3)
    rng = np.random.default_rng(11)
    n = env.action_space("collector_0").n

    def body():
        for _ in range(steps):
            env.step({"collector_0": rng.integers(0, n, size=worlds, dtype=np.int32)})

    body()
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        body()
        rates.append(steps * worlds / (time.perf_counter() - t))
    return statistics.median(rates)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--binary", default=os.environ.get("UAVARENA_BIN", "build/uavarena"))
    args = parser.parse_args()
    cpp, copies, views = [], [], []
    for _ in range(args.rounds):
        out = subprocess.run([args.binary, "bench", "--skip-players", "--repeats", "5"],
                             check=True, capture_output=True, text=True).stdout
        cpp.append(json.loads(out)["vec64_1thread"]["median"])
        copies.append(python_rate(copy=True))
        views.append(python_rate(copy=False))
    c, p, v = (statistics.median(x) for x in (cpp, copies, views))
    print(json.dumps({
        "unit": "env steps/s",
        "rounds": args.rounds,
        "cpp_vec64_1thread": {"median": c, "rounds": cpp},
        "python_vec64_copies": {"median": p, "rounds": copies, "ratio_to_cpp": p / c},
        "python_vec64_views": {"median": v, "rounds": views, "ratio_to_cpp": v / c},
    }, indent=2))


if __name__ == "__main__":
    main()
