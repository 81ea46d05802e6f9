# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_volumetric_strain.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" triaxial_volumetric_strain.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/triaxial_volumetric_strain.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: volumetric_strain' noenhanced
set xlabel 'time' noenhanced
set ylabel 'volumetric_strain' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($4) with lines lw 2 title 'volumetric_strain'
set output
