# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_walls.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" triaxial_walls.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/triaxial_walls.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: wall position' noenhanced
set xlabel 'time' noenhanced
set ylabel 'wall position' noenhanced
set logscale y
set format y '%.0e'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($6) with lines lw 2 title 'sigma_xx_wall', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($7) with lines lw 2 title 'sigma_yy_wall', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($8) with lines lw 2 title 'sigma_zz_wall', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($9) with lines lw 2 title 'p_wall', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($10) with lines lw 2 title 'q_wall', \
     '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using 1:($11) with lines lw 2 title 'q_over_p_wall'
set output
