# meta_game.png: redraw with `gnuplot meta_game.gp` in this directory.
if (!exists('outfile')) outfile = 'meta_game.png'
set terminal pngcairo size 820,520 font 'sans,11'
set output outfile
set title 'Meta-game per generation (meta-solver nash)'
set xlabel 'generation'
set ylabel 'mission score (success x DR)'
set xrange [-0.3:8.3]
set xtics 1
set grid
set offsets 0, 0, graph 0.05, graph 0.05
set datafile missing '?'
set key below center horizontal maxcols 2
plot 'meta_game.dat' using 1:2 with linespoints lw 2 pt 7 lc rgb '#3182bd' title 'Nash value', \
     '' using 1:4 with linespoints lw 2 pt 9 lc rgb '#31a354' title 'collector exploitability (fresh jammer)', \
     '' using 1:5 with linespoints lw 2 pt 11 dt 3 lc rgb '#756bb1' title 'jammer exploitability (fresh collector)'
