# Made by `grains plot`. Remake the figure with:  gnuplot series_stress.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" series_stress.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/series_stress.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'series: stress' noenhanced
set xlabel 'time' noenhanced
set ylabel 'stress' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($14) with lines lw 2 title 'contact_pressure', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($15) with lines lw 2 title 'contact_deviatoric', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($17) with lines lw 2 title 'wall_x-_stress', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($19) with lines lw 2 title 'wall_x+_stress', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($21) with lines lw 2 title 'wall_y-_stress', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($23) with lines lw 2 title 'wall_y+_stress', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($25) with lines lw 2 title 'wall_z-_stress', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($27) with lines lw 2 title 'wall_z+_stress'
set output
