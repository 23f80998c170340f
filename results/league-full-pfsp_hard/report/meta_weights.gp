# meta_weights.png: redraw with `gnuplot meta_weights.gp` in this directory.
if (!exists('outfile')) outfile = 'meta_weights.png'
set terminal pngcairo size 820,500 font 'sans,11'
set output outfile
set title 'Meta-strategies after generation 6 (pfsp_hard): opponent sampling weights'
set xlabel 'pool member'
set ylabel 'probability'
set xrange [-0.7:17.7]
set yrange [0:1.12]
set xtics ('c0' 0, 'c0b' 1, 'c1' 2, 'c2' 3, 'c3' 4, 'c4' 5, 'c5' 6, 'c6' 7, 'j0' 9, 'j0b' 10, 'j0c' 11, 'j1' 12, 'j2' 13, 'j3' 14, 'j4' 15, 'j5' 16, 'j6' 17) rotate by -45
set grid ytics
set style fill solid 0.85 border -1
set boxwidth 0.7
set key top center horizontal
plot 'meta_weights.dat' using 1:($5 == 0 ? $3 : 1/0) with boxes lc rgb '#3182bd' title 'collectors', \
     '' using 1:($5 == 1 ? $3 : 1/0) with boxes lc rgb '#de2d26' title 'jammers', \
     '' using 1:($3 >= 0.005 ? $3 : 1/0):(sprintf('%.2f', $3)) with labels offset 0,0.7 font 'sans,9' notitle, \
     '' using 1:4 with points pt 7 ps 1.3 lc rgb 'black' title 'Nash equilibrium'
