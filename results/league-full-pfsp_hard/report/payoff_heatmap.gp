# payoff_heatmap.png: redraw with `gnuplot payoff_heatmap.gp` in this directory.
if (!exists('outfile')) outfile = 'payoff_heatmap.png'
set terminal pngcairo size 800,680 font 'sans,11'
set output outfile
set title "Payoff matrix: collector's mission score (success x DR)\nmean ± s.e. over 300 episodes per cell"
set xlabel 'jammer (pool member)'
set ylabel 'collector (pool member)'
set cblabel 'mission score (success x DR)'
set xtics ('j0' 0, 'j0b' 1, 'j0c' 2, 'j1' 3, 'j2' 4, 'j3' 5, 'j4' 6, 'j5' 7, 'j6' 8)
set ytics ('c0' 0, 'c0b' 1, 'c1' 2, 'c2' 3, 'c3' 4, 'c4' 5, 'c5' 6, 'c6' 7)
set xrange [-0.5:8.5]
set yrange [7.5:-0.5]
set cbrange [0:1]
set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21908d', 0.75 '#5dc963', 1 '#fde725')
set tics nomirror out
set size ratio 0.888889
plot 'payoff_heatmap.dat' using 1:2:3 with image notitle, \
     '' using 1:2:(sprintf("%.2f\n±%.2f", $3, $4)):5 with labels tc rgb variable font 'sans,8' notitle
