# training_collectors.png: redraw with `gnuplot training_collectors.gp` in this directory.
if (!exists('outfile')) outfile = 'training_collectors.png'
set terminal pngcairo size 900,520 font 'sans,11'
set output outfile
set title 'Collector trainings in the league: episode return (moving average of 100 episodes)'
set xlabel 'learner steps of the member''s training'
set ylabel 'episode return (shaped reward)'
set grid
set key outside right top title 'member'
names = 'c1 c2 c3 c4 c5 c6'
plot for [i=1:words(names)] 'training_collectors.dat' index (i-1) using 1:2 with lines lw 2 title word(names, i)
