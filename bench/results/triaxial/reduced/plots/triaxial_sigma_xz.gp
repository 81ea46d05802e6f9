# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_sigma_xz.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" triaxial_sigma_xz.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/triaxial_sigma_xz.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: sigma_xz' noenhanced
set xlabel 'time' noenhanced
set ylabel 'sigma_xz' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($17) with lines lw 2 title 'sigma_xz'
set output
