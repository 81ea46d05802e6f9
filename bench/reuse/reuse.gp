# Support reuse: accuracy against time (bench/contact.md, "Support reuse"). From the root:
#   gnuplot -e "dir='bench/results/contact'" bench/reuse/reuse.gp
# Inputs: reuse_poly_e05.csv, reuse_poly_mixed.csv from build/bin/bench_support_reuse.
if (!exists("dir")) dir = 'bench/results/contact'
set datafile separator ','
set terminal pngcairo size 1200,480 font ',10'
set output dir.'/support_reuse.png'
set multiplot layout 1,2
set grid
set key top right
set logscale y
set format y '10^{%L}'
set xlabel 'CPU time per particle-step (us, one core)'
set ylabel 'depth change by the reuse, relative (|d - d_{exact}| / d)'
set title 'accuracy against time (labels: reuse\_tol; 0 = exact, plotted at 1e-13)'
f(x) = (x > 0) ? x : 1e-13
plot dir.'/reuse_poly_e05.csv' skip 1 using 4:(f($10)) with linespoints lw 2 pt 7 lc 1 title 'e = 0.5: max', \
     dir.'/reuse_poly_e05.csv' skip 1 using 4:(f($9)) with linespoints lw 2 pt 6 lc 1 dt 2 title 'e = 0.5: p99', \
     dir.'/reuse_poly_mixed.csv' skip 1 using 4:(f($10)) with linespoints lw 2 pt 5 lc 2 title 'e in [0.3, 1.8]: max', \
     dir.'/reuse_poly_mixed.csv' skip 1 using 4:(f($9)) with linespoints lw 2 pt 4 lc 2 dt 2 title 'e in [0.3, 1.8]: p99', \
     dir.'/reuse_poly_e05.csv' skip 1 using 4:(f($10)):(sprintf('%g', $1)) with labels offset 0,1 notitle
unset logscale y
set format y '%g'
set ylabel 'shape support points reused (%)'
set title 'reuse against tolerance'
set logscale x
set format x '10^{%L}'
set xlabel 'reuse\_tol (0 plotted at 1e-7)'
plot dir.'/reuse_poly_e05.csv' skip 1 using (($1>0)?$1:1e-7):($5*100) with linespoints lw 2 pt 7 title 'e = 0.5', \
     dir.'/reuse_poly_mixed.csv' skip 1 using (($1>0)?$1:1e-7):($5*100) with linespoints lw 2 pt 5 title 'e in [0.3, 1.8]'
unset multiplot
