set terminal pngcairo size 760,760 font 'sans,10'
if (!exists('outfile')) outfile = 'docs/figures/traj_urban_random_distilled.png'
set output outfile
set title "urban collector distilled on its own flights, 6 random buildings (seed 7)\nsuccess, DR 1.000, path 3608 m" noenhanced
set xrange [0:1000]
set yrange [0:1000]
set size square
set xlabel 'x (m)'
set ylabel 'y (m)'
set key outside bottom center horizontal
set object 1 rect from 0,0 to 100,100 fc rgb '#9ecae1' fs solid 0.6 noborder behind
set object 2 rect from 900,900 to 1000,1000 fc rgb '#a1d99b' fs solid 0.6 noborder behind
set object 10 polygon from 151.907,841.351 to 158.541,893.388 to 71.2479,904.518 to 64.613,852.481 to 151.907,841.351 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 11 polygon from 616.076,878.707 to 678.539,919.611 to 646.578,968.417 to 584.115,927.513 to 616.076,878.707 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 12 polygon from 564.462,232.195 to 569.57,311.075 to 512.282,314.785 to 507.174,235.905 to 564.462,232.195 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 13 polygon from 592.391,719.134 to 613.271,768.769 to 562.782,790.009 to 541.901,740.373 to 592.391,719.134 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 14 polygon from 682.741,380.414 to 722.354,408.383 to 677.484,471.934 to 637.871,443.965 to 682.741,380.414 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set object 15 polygon from 426.966,894.445 to 461.71,935.381 to 395.249,991.79 to 360.505,950.854 to 426.966,894.445 fc rgb '#bdbdbd' fs solid 0.9 border lc rgb '#636363' behind
set palette defined (0 '#08306b', 1 '#e6550d', 2 '#31a354', 3 '#756bb1', 4 '#636363')
set cbrange [0:4]
unset colorbox
plot keyentry with boxes fc rgb '#9ecae1' fs solid 0.6 noborder title 'departure area', \
     keyentry with boxes fc rgb '#a1d99b' fs solid 0.6 noborder title 'landing area', \
     'docs/figures/traj_urban_random_distilled_traffic.dat' with linespoints dt 2 lc rgb '#444444' pt 7 ps 0.2 title 'T2 UAVs', \
     'docs/figures/traj_urban_random_distilled_collectors.dat' using 1:2:3 with linespoints lw 2 pt 7 ps 0.3 lc palette title 'collectors', \
     'docs/figures/traj_urban_random_distilled_devices.dat' using 1:2:3 with points pt 9 ps 1.4 lc palette title 'IoT devices', \
     'docs/figures/traj_urban_random_distilled_ends.dat' index 0 with points pt 5 ps 1.6 lc rgb 'black' title 'start', \
     'docs/figures/traj_urban_random_distilled_ends.dat' index 1 with points pt 3 ps 2.2 lw 2 lc rgb 'black' title 'end'
