# meta_weights.png: redraw with `gnuplot meta_weights.gp` in this directory.
if (!exists('outfile')) outfile = 'meta_weights.png'
set terminal pngcairo size 820,500 font 'sans,11'
set output outfile
set title 'Meta-strategies after generation 8 (nash): opponent sampling weights'
set xlabel 'pool member'
set ylabel 'probability'
set xrange [-0.7:38.7]
set yrange [0:1.12]
set xtics ('c0' 0, 'c0b' 1, 'c1' 2, 'c1b' 3, 'c2' 4, 'c2b' 5, 'c3' 6, 'c3b' 7, 'c4' 8, 'c4b' 9, 'c5' 10, 'c5b' 11, 'c6' 12, 'c6b' 13, 'c7' 14, 'c7b' 15, 'c8' 16, 'c8b' 17, 'j0' 19, 'j0b' 20, 'j0c' 21, 'j0d' 22, 'j1' 23, 'j1b' 24, 'j2' 25, 'j2b' 26, 'j3' 27, 'j3b' 28, 'j4' 29, 'j4b' 30, 'j5' 31, 'j5b' 32, 'j6' 33, 'j6b' 34, 'j7' 35, 'j7b' 36, 'j8' 37, 'j8b' 38) rotate by -45
set grid ytics
set style fill solid 0.85 border -1
set boxwidth 0.7
set key outside below center horizontal
plot 'meta_weights.dat' using 1:($5 == 0 ? $3 : 1/0) with boxes lc rgb '#3182bd' title 'collectors', \
     '' using 1:($5 == 1 ? $3 : 1/0) with boxes lc rgb '#de2d26' title 'jammers', \
     '' using 1:($3 >= 0.005 ? $3 : 1/0):(sprintf('%.2f', $3)) with labels offset 0,0.7 font 'sans,9' notitle
