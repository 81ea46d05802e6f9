# Made by `grains plot`. Remake the figure with:  gnuplot series_contacts.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" series_contacts.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/series_contacts.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'series: contacts' noenhanced
set xlabel 'time' noenhanced
set ylabel 'contacts' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($12) with lines lw 2 title 'contacts'
set output
