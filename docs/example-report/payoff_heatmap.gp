# payoff_heatmap.png: redraw with `gnuplot payoff_heatmap.gp` in this directory.
if (!exists('outfile')) outfile = 'payoff_heatmap.png'
set terminal pngcairo size 848,788 font 'sans,11'
set output outfile
set title "Payoff matrix: collector's mission score (success x DR)\nmean ± s.e. over 100 episodes per cell"
set xlabel 'jammer (pool member)'
set ylabel 'collector (pool member)'
set cblabel 'mission score (success x DR)'
set xtics ('j0' 0, 'j1' 1, 'j2' 2, 'j3' 3, 'j4' 4, 'j5' 5, 'j6' 6)
set ytics ('c0' 0, 'c1' 1, 'c2' 2, 'c3' 3, 'c4' 4, 'c5' 5, 'c6' 6)
set xrange [-0.5:6.5]
set yrange [6.5:-0.5]
set cbrange [0:1]
set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21908d', 0.75 '#5dc963', 1 '#fde725')
set tics nomirror out
set size ratio 1
plot 'payoff_heatmap.dat' using 1:2:3 with image notitle, \
     '' using 1:2:(sprintf("%.2f\n±%.2f", $3, $4)):5 with labels tc rgb variable font 'sans,10' notitle
