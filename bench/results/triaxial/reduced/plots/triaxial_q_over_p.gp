# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_q_over_p.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" triaxial_q_over_p.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/triaxial_q_over_p.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: q_over_p' noenhanced
set xlabel 'time' noenhanced
set ylabel 'q_over_p' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($20) with lines lw 2 title 'q_over_p'
set output
