# QMC mass-property error against samples (left) and against time (right), beside the
# closed form's time. Usage:
#   gnuplot -e "csv='bench/results/shape/mass_qmc.csv'; out='bench/results/shape/mass_qmc.png'" bench/mass_qmc.gp
if (!exists("csv")) csv = 'bench/results/shape/mass_qmc.csv'
if (!exists("out")) out = 'bench/results/shape/mass_qmc.png'
set terminal pngcairo size 1400,560 font ",11"
set output out
set datafile separator ","
set key autotitle columnhead
set logscale xy
set format x "10^{%L}"
set format y "10^{%L}"
set grid
set multiplot layout 1,2 title "Quasi-Monte-Carlo (scrambled Sobol, 16 replicates) vs closed form"
set xlabel "samples per replicate N"
set ylabel "relative error (pooled over 16 replicates)"
plot for [s in "reference blocky sharp"] csv using (strcol(1) eq s ? $3 : 1/0):6 with linespoints title s." volume", \
     for [s in "reference blocky sharp"] csv using (strcol(1) eq s ? $3 : 1/0):10 with linespoints dt 2 title s." products of inertia", \
     csv using (strcol(1) eq "reference" ? $3 : 1/0):(0.3*$3**(-2.0/3)) with lines lc rgb "gray" dt 3 title "N^{-2/3}"
set xlabel "seconds (16 replicates)"
set ylabel "relative volume error"
plot for [s in "reference blocky sharp"] csv using (strcol(1) eq s ? 16*$5 : 1/0):6 with linespoints title s, \
     for [s in "reference blocky sharp"] csv using (strcol(1) eq s ? $11 : 1/0):(1e-15) with points pt 7 ps 2 title s." closed form (time; error ~1e-15)"
unset multiplot
