# training_jammers.png: redraw with `gnuplot training_jammers.gp` in this directory.
if (!exists('outfile')) outfile = 'training_jammers.png'
set terminal pngcairo size 900,520 font 'sans,11'
set output outfile
set title 'Jammer trainings in the league: episode return (moving average of 100 episodes)'
set xlabel 'learner steps of the member''s training'
set ylabel 'episode return (shaped reward)'
set grid
set key outside right top title 'member'
names = 'j1 j1b j2 j2b j3 j3b j4 j4b j5 j5b j6 j6b j7 j7b j8 j8b'
plot for [i=1:words(names)] 'training_jammers.dat' index (i-1) using 1:2 with lines lw 2 title word(names, i)
