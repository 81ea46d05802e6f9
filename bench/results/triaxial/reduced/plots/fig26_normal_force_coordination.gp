# Made by `grains plot`. Remake the figure with:  gnuplot fig26_normal_force_coordination.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" fig26_normal_force_coordination.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/fig26_normal_force_coordination.png'
set encoding utf8
set terminal pngcairo size 1000,900 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set multiplot layout 2,1 title 'mean normal force and coordination number against axial strain (paper Fig. 26)' noenhanced
set xlabel 'axial strain ε_a (%)'
set ylabel 'mean normal contact force (N)'
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using (100*($3)):($21) with lines lw 2 title 'triaxial.csv'
set xlabel 'axial strain ε_a (%)'
set ylabel 'coordination number Z'
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using (100*($3)):($22) with lines lw 2 title 'triaxial.csv'
unset multiplot
set output
