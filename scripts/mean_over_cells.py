#!/usr/bin/env python3
"""Mean mission score over several cells played on the same episodes, with a 95% interval.

usage: scripts/mean_over_cells.py EPISODES.csv...   (files written by `uavarena eval
--episodes-csv`, one per opponent, the same --seed and --episodes in each)

Each episode's score is averaged over the cells first (the cells share their episodes), then
a percentile bootstrap over episodes (2000 resamples, seed 7) gives the interval.
"""
import csv
import random
import sys


def scores(path):
    out = []
    for r in csv.DictReader(open(path)):
        avail = float(r["bits_available"])
        dr = float(r["bits_collected"]) / avail if avail > 0 else 0.0
        out.append(float(r["success"]) * dr)
    return out


def main(paths):
    if not paths:
        sys.exit(__doc__)
    cells = [scores(p) for p in paths]
    n = len(cells[0])
    if any(len(c) != n for c in cells):
        sys.exit("the files hold different numbers of episodes")
    per = [sum(c[i] for c in cells) / len(cells) for i in range(n)]
    rng = random.Random(7)
    boot = sorted(sum(per[rng.randrange(n)] for _ in range(n)) / n for _ in range(2000))
    for p, c in zip(paths, cells):
        print(f"{p}: {sum(c) / n:.4f}")
    print(f"mean over {len(cells)} cells: {sum(per) / n:.4f} [{boot[50]:.4f}, {boot[1949]:.4f}]")


if __name__ == "__main__":
    main(sys.argv[1:])
