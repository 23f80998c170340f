# payoff_heatmap.png: redraw with `gnuplot payoff_heatmap.gp` in this directory.
if (!exists('outfile')) outfile = 'payoff_heatmap.png'
set terminal pngcairo size 1460,1280 font 'sans,11'
set output outfile
set title "Payoff matrix: collector's mission score (success x DR)\nmean ± s.e. over 300 episodes per cell"
set xlabel 'jammer (pool member)'
set ylabel 'collector (pool member)'
set cblabel 'mission score (success x DR)'
set xtics ('j0' 0, 'j0b' 1, 'j0c' 2, 'j0d' 3, 'j1' 4, 'j1b' 5, 'j2' 6, 'j2b' 7, 'j3' 8, 'j3b' 9, 'j4' 10, 'j4b' 11, 'j5' 12, 'j5b' 13, 'j6' 14, 'j6b' 15, 'j7' 16, 'j7b' 17, 'j8' 18, 'j8b' 19)
set ytics ('c0' 0, 'c0b' 1, 'c1' 2, 'c1b' 3, 'c2' 4, 'c2b' 5, 'c3' 6, 'c3b' 7, 'c4' 8, 'c4b' 9, 'c5' 10, 'c5b' 11, 'c6' 12, 'c6b' 13, 'c7' 14, 'c7b' 15, 'c8' 16, 'c8b' 17)
set xrange [-0.5:19.5]
set yrange [17.5:-0.5]
set cbrange [0:1]
set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21908d', 0.75 '#5dc963', 1 '#fde725')
set tics nomirror out
set size ratio 0.9
plot 'payoff_heatmap.dat' using 1:2:3 with image notitle, \
     '' using 1:2:(sprintf("%.2f\n±%.2f", $3, $4)):5 with labels tc rgb variable font 'sans,8' notitle
