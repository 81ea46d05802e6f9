# The expansion packings (seed Fig. 21): coordination-number PDF after consolidation, and
# void ratio / coordination / kinetic energy against time.
# Run from the repository root:  gnuplot bench/expansion.gp
set terminal pngcairo size 1400,450 font ",10"
set output "bench/results/expansion/expansion.png"
set datafile separator ","
set multiplot layout 1,3
set title "coordination (walls included) after consolidation to 10 kPa"
set xlabel "contacts per grain"; set ylabel "fraction of grains"
set style fill solid 0.5
set boxwidth 0.4
plot "bench/results/expansion/poly/coordination.csv" every ::1 using ($2==1 ? $1-0.2 : 1/0):4 with boxes title "5000 poly-superellipsoids", \
     "bench/results/expansion/spheres/coordination.csv" every ::1 using ($2==1 ? $1+0.2 : 1/0):4 with boxes title "5000 spheres"
set title "void ratio and mean coordination (grain-grain)"
set xlabel "t (s)"; set ylabel "void ratio"; set y2label "mean coordination"
set ytics nomirror; set y2tics; set yrange [0.45:0.8]; set y2range [0:9]
plot "bench/results/expansion/poly/series.csv" every ::1 using 1:11 with lines lw 2 title "e, poly", \
     "bench/results/expansion/spheres/series.csv" every ::1 using 1:11 with lines lw 2 title "e, spheres", \
     "bench/results/expansion/poly/series.csv" every ::1 using 1:10 axes x1y2 with lines dt 2 title "Z, poly", \
     "bench/results/expansion/spheres/series.csv" every ::1 using 1:10 axes x1y2 with lines dt 2 title "Z, spheres"
unset y2tics; unset y2label; set yrange [*:*]
set title "kinetic energy"
set logscale y; set format y "%.0e"; set ylabel "J"
plot "bench/results/expansion/poly/series.csv" every ::1 using 1:($6>0?$6:1/0) with lines title "poly", \
     "bench/results/expansion/spheres/series.csv" every ::1 using 1:($6>0?$6:1/0) with lines title "spheres", \
     "bench/results/expansion/spheres/series.csv" every ::1 using 1:($5>0?$5:1/0) with lines dt 2 title "spheres, rotational"
unset multiplot
