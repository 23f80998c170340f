# trajectory.png: redraw with `gnuplot trajectory.gp` in this directory.
set terminal pngcairo size 760,760 font 'sans,10'
if (!exists('outfile')) outfile = 'trajectory.png'
set output outfile
set title "collector c4b vs jammer j0b (Nash-heaviest), evaluation episode 0\nsuccess, DR 0.482, path 4320 m" noenhanced
set xrange [0:1000]
set yrange [0:1000]
set size square
set xlabel 'x (m)'
set ylabel 'y (m)'
set key outside bottom center horizontal
set object 1 rect from 0,0 to 100,100 fc rgb '#9ecae1' fs solid 0.6 noborder behind
set object 2 rect from 900,900 to 1000,1000 fc rgb '#a1d99b' fs solid 0.6 noborder behind
set palette defined (0 '#08306b', 1 '#e6550d', 2 '#31a354', 3 '#756bb1', 4 '#636363')
set cbrange [0:4]
unset colorbox
plot keyentry with boxes fc rgb '#9ecae1' fs solid 0.6 noborder title 'departure area', \
     keyentry with boxes fc rgb '#a1d99b' fs solid 0.6 noborder title 'landing area', \
     'trajectory_traffic.dat' with linespoints dt 2 lc rgb '#444444' pt 7 ps 0.2 title 'T2 UAVs', \
     'trajectory_collectors.dat' using 1:2:3 with linespoints lw 2 pt 7 ps 0.3 lc palette title 'collectors', \
     'trajectory_jammer.dat' with linespoints lw 2 pt 7 ps 0.3 lc rgb '#de2d26' title 'jammer', \
     'trajectory_devices.dat' using 1:2:3 with points pt 9 ps 1.4 lc palette title 'IoT devices', \
     'trajectory_ends.dat' index 0 with points pt 5 ps 1.6 lc rgb 'black' title 'start', \
     'trajectory_ends.dat' index 1 with points pt 3 ps 2.2 lw 2 lc rgb 'black' title 'end'
