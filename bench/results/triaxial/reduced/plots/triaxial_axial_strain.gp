# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_axial_strain.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" triaxial_axial_strain.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/triaxial_axial_strain.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: axial_strain' noenhanced
set xlabel 'time' noenhanced
set ylabel 'axial_strain' noenhanced
set logscale y
set format y '%.0e'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($3) with lines lw 2 title 'axial_strain'
set output
