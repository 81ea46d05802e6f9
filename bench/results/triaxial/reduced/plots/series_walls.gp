# Made by `grains plot`. Remake the figure with:  gnuplot series_walls.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" series_walls.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/series_walls.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'series: wall position' noenhanced
set xlabel 'time' noenhanced
set ylabel 'wall position' noenhanced
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($16) with lines lw 2 title 'wall_x-_position', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($18) with lines lw 2 title 'wall_x+_position', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($20) with lines lw 2 title 'wall_y-_position', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($22) with lines lw 2 title 'wall_y+_position', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($24) with lines lw 2 title 'wall_z-_position', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/series.csv' skip 1 using 1:($26) with lines lw 2 title 'wall_z+_position'
set output
