# training_collectors.png: redraw with `gnuplot training_collectors.gp` in this directory.
if (!exists('outfile')) outfile = 'training_collectors.png'
set terminal pngcairo size 900,520 font 'sans,11'
set output outfile
set title 'Collector trainings in the league: episode return (moving average of 100 episodes)'
set xlabel 'learner steps of the member''s training'
set ylabel 'episode return (shaped reward)'
set grid
set key outside right top title 'member'
names = 'c1 c1b c2 c2b c3 c3b c4 c4b c5 c5b c6 c6b c7 c7b c8 c8b'
plot for [i=1:words(names)] 'training_collectors.dat' index (i-1) using 1:2 with lines lw 2 title word(names, i)
