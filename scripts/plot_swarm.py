#!/usr/bin/env python3
"""Fig. 2 of the paper: APL, CR, SR and DR against the number of devices for 1, 2 and 4
collectors, as grouped bars with 95% interval whiskers.

Input: lines "k=K n=N {eval --json output}" (see docs/results.md, "Swarm").
usage: scripts/plot_swarm.py TABLE.txt OUT.png [TITLE]
"""
import json
import subprocess
import sys
import tempfile

rows = {}
for line in open(sys.argv[1]):
    k, n, js = line.split(" ", 2)
    rows[(int(k[2:]), int(n[2:]))] = json.loads(js)
ks = sorted({k for k, _ in rows})
ns = sorted({n for _, n in rows})
out, title = sys.argv[2], (sys.argv[3] if len(sys.argv) > 3 else "")
with tempfile.NamedTemporaryFile("w", suffix=".dat", delete=False) as f:
    for n in ns:
        vals = []
        for k in ks:
            d = rows[(k, n)]
            for m in ("apl", "cr", "sr", "dr"):
                vals += [d[m], d[m + "_ci"][0], d[m + "_ci"][1]]
        f.write(f"{n} " + " ".join(f"{v:.6g}" for v in vals) + "\n")
    dat = f.name
panels = [("apl", "average path length (m)", 0), ("cr", "collision rate", 1),
          ("sr", "success rate", 2), ("dr", "data collection rate", 3)]
gp = [f"set terminal pngcairo size 1100,800 font 'sans,10'", f"set output '{out}'",
      f"set multiplot layout 2,2 title '{title}' noenhanced", "set style data histogram",
      "set style histogram errorbars gap 1 lw 1", "set style fill solid 0.7 border -1",
      "set grid ytics", "set key top left", "set xlabel 'number of IoT devices'"]
for metric, label, m in panels:
    gp.append(f"set ylabel '{label}'")
    gp.append("set yrange [0:*]" if metric in ("apl", "cr") else "set yrange [0:1.25]")
    gp.append("set key top left" if metric in ("apl", "cr") else "set key top center horizontal")
    parts = []
    for i, k in enumerate(ks):
        col = 2 + (i * 4 + m) * 3
        parts.append(f"'{dat}' using {col}:{col+1}:{col+2}:xtic(1) title '{k} collector{'s' if k > 1 else ''}'")
    gp.append("plot " + ", ".join(parts))
gp.append("unset multiplot")
subprocess.run(["gnuplot"], input="\n".join(gp), text=True, check=True)
print("wrote", out)
