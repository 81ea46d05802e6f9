# Accuracy against time of the carried contacts ([contact] carry_steps, carry_tol) for
# bench/dem.md ("Carrying touching contacts between solves"), from bench_support_reuse's rows
# (one per scene and setting). Run from the repository root:
#   gnuplot -e "csv='bench/results/dem/carry_2026-12-20.csv'; out='bench/results/dem/carry.png'" bench/carry.gp
if (!exists("csv")) csv = 'bench/results/dem/carry_2026-12-20.csv'
if (!exists("out")) out = 'bench/results/dem/carry.png'
set datafile separator ','
set terminal pngcairo size 1200,480 font ',10'
set output out
set multiplot layout 1,2
set logscale y
set format y '10^{%L}'
set grid
set key top right
set xlabel 'CPU time per particle-step (us, one thread)'
# Columns: 1 scene, 2 carry_steps, 3 carry_tol, 7 us per particle-step, 15 re-solve error
# p99, 16 its max, 17 the normal's largest error (rad).
sel(s, c) = strcol(1) eq s ? column(c) : NaN
set ylabel 'depth error against an exact re-solve (relative to the depth)'
set title 'depth: p99 (solid) and max (dashed); labels: carry\_steps / carry\_tol'
plot csv skip 1 using (sel('settled_poly_1000', 7)):15 with linespoints lw 2 pt 7 lc 1 title 'settled 1000 poly', \
     csv skip 1 using (sel('settled_poly_1000', 7)):16 with linespoints lw 1 dt 2 pt 6 lc 1 notitle, \
     csv skip 1 using (sel('settled_poly_1000', 7)):15:(sprintf('%s/%s', strcol(2), strcol(3))) with labels offset 0,1 font ',8' notitle, \
     csv skip 1 using (sel('settled_poly_1000_fixed', 7)):15 with points pt 5 ps 1.5 lc 4 title 'settled, fixed every 8th (no control)', \
     csv skip 1 using (sel('settled_poly_1000_fixed', 7)):16 with points pt 4 ps 1.5 lc 4 notitle, \
     csv skip 1 using (sel('shearing_poly_500', 7)):15 with linespoints lw 2 pt 9 lc 2 title 'shearing 500 poly (dt 1e-5)', \
     csv skip 1 using (sel('shearing_poly_500', 7)):16 with linespoints lw 1 dt 2 pt 8 lc 2 notitle
set ylabel 'largest normal error (rad)'
set title 'normal against an exact re-solve'
plot csv skip 1 using (sel('settled_poly_1000', 7)):17 with linespoints lw 2 pt 7 lc 1 title 'settled 1000 poly', \
     csv skip 1 using (sel('settled_poly_1000_fixed', 7)):17 with points pt 5 ps 1.5 lc 4 title 'settled, fixed every 8th', \
     csv skip 1 using (sel('shearing_poly_500', 7)):17 with linespoints lw 2 pt 9 lc 2 title 'shearing 500 poly'
unset multiplot
