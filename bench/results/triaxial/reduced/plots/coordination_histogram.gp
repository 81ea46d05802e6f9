# Made by `grains plot`. Remake the figure with:  gnuplot coordination_histogram.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" coordination_histogram.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/coordination_histogram.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'coordination: distribution per stage' noenhanced
set xlabel 'coordination' noenhanced
set ylabel 'fraction' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/coordination.csv' skip 1 using 1:(($2)==0 ? ($4) : 1/0) with linespoints lw 2 pt 7 title 'stage 0', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/coordination.csv' skip 1 using 1:(($2)==1 ? ($4) : 1/0) with linespoints lw 2 pt 7 title 'stage 1', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/coordination.csv' skip 1 using 1:(($2)==2 ? ($4) : 1/0) with linespoints lw 2 pt 7 title 'stage 2'
set output
