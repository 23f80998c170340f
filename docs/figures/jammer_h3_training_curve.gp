# gnuplot docs/figures/jammer_h3_training_curve.gp  (data: the validation loop of models/README.md, "jammer.pt", session 9)
set terminal pngcairo size 900,540
set output 'docs/figures/jammer_h3_training_curve.png'
set title "Collector score against the learned jammer (3 s flags) by training steps\nvalidation seed 2000, 300 episodes per point\ndashed: chase; dotted: intercept with the same 3 s flags" noenhanced
set xlabel 'jammer learner steps (thousands)'
set xrange [0:1050]
set ylabel 'collector mission score (lower = stronger jammer)'
set key outside right
set yrange [0:0.65]
f = 'docs/figures/jammer_h3_training_curve.dat'
plot f u ($1/1000):2 w lp lc 1 pt 7 t 'greedy', f u ($1/1000):5 w l lc 1 dt 2 t 'greedy vs chase', f u ($1/1000):8 w l lc 1 dt 3 t 'greedy vs intercept-3s', \
     f u ($1/1000):3 w lp lc 2 pt 7 t 'evade', f u ($1/1000):6 w l lc 2 dt 2 t 'evade vs chase', f u ($1/1000):9 w l lc 2 dt 3 t 'evade vs intercept-3s', \
     f u ($1/1000):4 w lp lc 3 pt 7 t 'v5', f u ($1/1000):7 w l lc 3 dt 2 t 'v5 vs chase', f u ($1/1000):10 w l lc 3 dt 3 t 'v5 vs intercept-3s'
