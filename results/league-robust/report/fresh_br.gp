# fresh_br.png: redraw with `gnuplot fresh_br.gp` in this directory.
if (!exists('outfile')) outfile = 'fresh_br.png'
set terminal pngcairo size 820,520 font 'sans,11'
set output outfile
set title 'Exploitability by fresh best responses'
set xlabel 'generation'
set ylabel 'exploitability (mission score)'
set xtics 1
set grid
set key below center horizontal
set offsets 0.3, 0.3, graph 0.05, graph 0.05
plot 'fresh_br.dat' using 1:2:3:4 with yerrorlines lw 2 pt 7 lc rgb '#31a354' title 'collector (fresh jammer BR)', \
     '' using 1:5:6:7 with yerrorlines lw 2 pt 11 dt 3 lc rgb '#756bb1' title 'jammer (fresh collector BR)'
