# gnuplot docs/figures/jammer_training_curve.gp  (data: the validation loop of models/README.md, "jammer.pt")
set terminal pngcairo size 800,520
set output 'docs/figures/jammer_training_curve.png'
set title "Collector mission score against the learned jammer's training steps\n(validation seed 2000, 300 episodes per point; dashed: chase, dotted: guard)" noenhanced
set xlabel 'jammer learner steps'
set ylabel 'collector mission score (lower = stronger jammer)'
set key outside right
set yrange [0:0.75]
f = 'docs/figures/jammer_training_curve.dat'
plot f u 1:2 w lp lc 1 pt 7 t 'greedy', f u 1:5 w l lc 1 dt 2 t 'greedy vs chase', f u 1:8 w l lc 1 dt 3 t 'greedy vs guard', \
     f u 1:3 w lp lc 2 pt 7 t 'evade', f u 1:6 w l lc 2 dt 2 t 'evade vs chase', f u 1:9 w l lc 2 dt 3 t 'evade vs guard', \
     f u 1:4 w lp lc 3 pt 7 t 'v5', f u 1:7 w l lc 3 dt 2 t 'v5 vs chase', f u 1:10 w l lc 3 dt 3 t 'v5 vs guard'
