#!/usr/bin/env bash
# Plots a training run's held-out evaluations (DIR/eval.csv): SR and DR against wall time.
# usage: scripts/plot_training.sh RUN_DIR [OUT.png]
set -euo pipefail
dir=${1:?usage: plot_training.sh RUN_DIR [OUT.png]}
out=${2:-$dir/sr_vs_wall.png}
[ -f "$dir/eval.csv" ] || { echo "plot_training: $dir/eval.csv not found" >&2; exit 2; }
gnuplot <<GP
set datafile separator ','
set terminal pngcairo size 900,540 font 'sans,11'
set output '$out'
set title 'D3QN collector: held-out evaluation during training'
set xlabel 'wall time (min)'
set ylabel 'rate'
set yrange [0:1.05]
set grid
set key bottom right
plot '$dir/eval.csv' skip 1 using (\$2/60):3 with linespoints lw 2 title 'SR', \
     '' skip 1 using (\$2/60):4 with linespoints lw 2 title 'DR (successful missions)', \
     '' skip 1 using (\$2/60):5 with linespoints lw 2 title 'CR'
GP
echo "wrote $out"
