#!/usr/bin/env python3
"""The objective of a tune run over its evaluations: each evaluation's mean over training seeds
with its 95% interval, and the best so far.

usage: scripts/plot_tune.py EVALS.csv OUT.png TITLE [YLABEL]   (evals.csv of `uavarena tune`)
"""
import csv
import subprocess
import sys
import tempfile

evals, out, title = sys.argv[1], sys.argv[2], sys.argv[3]
ylabel = sys.argv[4] if len(sys.argv) > 4 else "objective (validation)"
rows = list(csv.DictReader(open(evals)))
with tempfile.NamedTemporaryFile("w", suffix=".dat", delete=False) as data:
    best = float("-inf")
    for r in rows:
        score = float(r["score"])
        best = max(best, score)
        data.write(f'{r["id"]} {score} {r["ci_lo"]} {r["ci_hi"]} {best}\n')
script = f"""set terminal pngcairo size 900,520 font ",11"
set output "{out}"
set title "{title}" noenhanced
set xlabel "evaluation"
set ylabel "{ylabel}"
set key bottom right
set grid ytics
set xtics 1
set offsets 0.5, 0.5, 0, 0
plot "{data.name}" using 1:2:3:4 with yerrorbars pt 7 lc rgb "#3182bd" title "mean over training seeds, 95% interval", \\
     "{data.name}" using 1:5 with steps lw 2 lc rgb "#de2d26" title "best so far"
"""
subprocess.run(["gnuplot"], input=script, text=True, check=True)
print("wrote", out)
