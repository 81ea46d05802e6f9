# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_energy.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" triaxial_energy.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/triaxial_energy.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: energy' noenhanced
set xlabel 'time' noenhanced
set ylabel 'energy' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($25) with lines lw 2 title 'kinetic_energy'
set output
