# Plots for bench/contact.md from bench_contact's CSVs. Run from the repository root:
#   gnuplot -e "dir='bench/results/contact'" bench/contact.gp
if (!exists("dir")) dir = 'bench/results/contact'
set datafile separator ','
set terminal pngcairo size 1200,480 font ',10'
groups = "poly-superellipsoid superellipsoid ellipsoid"

# Fig. 16: CDFs of the relative contact-point and depth errors (hybrid, default and the
# seed's tolerances).
set output dir.'/error_cdf.png'
set multiplot layout 1,2
set logscale x
set format x '10^{%L}'
set xrange [1e-16:1]
set yrange [0:1.0]
set key right bottom
set grid
set xlabel 'relative contact-point error |p'' - p| / r'
set ylabel 'CDF'
set title 'contact point (hybrid; solid: default tolerances, dashed: seed tolerances)'
plot for [g in groups] dir.'/cdf_'.g.'_hybrid.csv' skip 1 using 1:3 with lines lw 2 title g, \
     for [g in groups] dir.'/cdf_'.g.'_hybrid-seed-tol.csv' skip 1 using 1:3 with lines dt 2 lw 1.5 title g.' (seed tol)'
set xlabel 'relative depth error |d'' - d| / d'
set title 'penetration depth'
plot for [g in groups] dir.'/cdf_'.g.'_hybrid.csv' skip 1 using 2:3 with lines lw 2 title g, \
     for [g in groups] dir.'/cdf_'.g.'_hybrid-seed-tol.csv' skip 1 using 2:3 with lines dt 2 lw 1.5 title g.' (seed tol)'
unset multiplot

# Fig. 17: iterations (PDF) and support calls (CDF), cold and warm.
set output dir.'/iterations.png'
set multiplot layout 1,2
unset logscale x
set format x '%g'
set xrange [0:30]
set yrange [0:*]
set xlabel 'iterations'
set ylabel 'fraction of pairs'
set title 'LM iterations, hybrid, cold start'
set style data linespoints
plot for [g in groups] '< awk -F, ''$1=="'.g.'" && $2=="hybrid"'' '.dir.'/iterations.csv' using 3:4 lw 2 title g
set xrange [0:70]
set yrange [0:1]
set xlabel 'support calls'
set ylabel 'CDF'
set title 'support calls (solid: hybrid cold, dashed: hybrid warm, dotted: GJK only)'
plot for [g in groups] '< awk -F, ''$1=="'.g.'" && $2=="hybrid"'' '.dir.'/calls.csv' using 3:4 with steps lw 2 title g, \
     for [g in groups] '< awk -F, ''$1=="'.g.'" && $2=="hybrid-warm"'' '.dir.'/calls.csv' using 3:4 with steps dt 2 lw 2 title g.' warm', \
     for [g in groups] '< awk -F, ''$1=="'.g.'" && $2=="gjk"'' '.dir.'/calls.csv' using 3:4 with steps dt 3 lw 1.5 title g.' gjk'
unset multiplot

# What accuracy costs: p99.9 contact-point error against CPU ns per detection, every
# method and tolerance (cold), per group.
set output dir.'/accuracy_vs_time.png'
set terminal pngcairo size 800,560 font ',10'
set logscale xy
set format x '%g'
set format y '10^{%L}'
set xrange [*:*]
set yrange [*:*]
set xlabel 'CPU ns per detection (cold)'
set ylabel 'p99.9 relative contact-point error'
set title 'accuracy against time (labels: method / tolerance)'
set key left bottom
plot for [g in groups] '< awk -F, ''$1=="'.g.'" && $3=="cold"'' '.dir.'/summary.csv' using 20:6 with points pt 7 ps 1.2 title g, \
     '< awk -F, ''$1=="poly-superellipsoid" && $3=="cold"'' '.dir.'/summary.csv' using 20:6:2 with labels offset 0,1 font ',8' notitle
