# Made by `grains plot`. Remake the figure with:  gnuplot series_energy.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" series_energy.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/series_energy.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'series: energy' noenhanced
set xlabel 'time' noenhanced
set ylabel 'energy' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($4) with lines lw 2 title 'kinetic_translational', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($5) with lines lw 2 title 'kinetic_rotational', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($6) with lines lw 2 title 'kinetic_total', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($7) with lines lw 2 title 'potential', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($8) with lines lw 2 title 'elastic_energy', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($9) with lines lw 2 title 'total_energy'
set output
