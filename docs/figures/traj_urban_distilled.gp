set terminal pngcairo size 760,760 font 'sans,10'
if (!exists('outfile')) outfile = 'docs/figures/traj_urban_distilled.png'
set output outfile
set title "urban collector distilled on its own flights (models/collector_urban.pt), configs/urban.ini\nsuccess, DR 1.000, path 4169 m" noenhanced
set xrange [0:1000]
set yrange [0:1000]
set size square
set xlabel 'x (m)'
set ylabel 'y (m)'
set key outside bottom center horizontal
set object 1 rect from 0,0 to 100,100 fc rgb '#9ecae1' fs solid 0.6 noborder behind
set object 2 rect from 900,900 to 1000,1000 fc rgb '#a1d99b' fs solid 0.6 noborder behind
set object 10 polygon from 300,300 to 380,300 to 380,380 to 300,380 to 300,300 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 11 polygon from 600,200 to 680,200 to 680,290 to 600,290 to 600,200 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 12 polygon from 250,620 to 340,620 to 340,700 to 250,700 to 250,620 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 13 polygon from 620,600 to 720,600 to 720,680 to 620,680 to 620,600 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 14 circle at 500,500 size 60 fc rgb '#fcbba1' fs solid 0.7 noborder behind
set object 15 circle at 820,350 size 40 fc rgb '#fcbba1' fs solid 0.7 noborder behind
set palette defined (0 '#08306b', 1 '#e6550d', 2 '#31a354', 3 '#756bb1', 4 '#636363')
set cbrange [0:4]
unset colorbox
plot keyentry with boxes fc rgb '#9ecae1' fs solid 0.6 noborder title 'departure area', \
     keyentry with boxes fc rgb '#a1d99b' fs solid 0.6 noborder title 'landing area', \
     'docs/figures/traj_urban_distilled_traffic.dat' with linespoints dt 2 lc rgb '#444444' pt 7 ps 0.2 title 'T2 UAVs', \
     'docs/figures/traj_urban_distilled_collectors.dat' using 1:2:3 with linespoints lw 2 pt 7 ps 0.3 lc palette title 'collectors', \
     'docs/figures/traj_urban_distilled_devices.dat' using 1:2:3 with points pt 9 ps 1.4 lc palette title 'IoT devices', \
     'docs/figures/traj_urban_distilled_ends.dat' index 0 with points pt 5 ps 1.6 lc rgb 'black' title 'start', \
     'docs/figures/traj_urban_distilled_ends.dat' index 1 with points pt 3 ps 2.2 lw 2 lc rgb 'black' title 'end'
