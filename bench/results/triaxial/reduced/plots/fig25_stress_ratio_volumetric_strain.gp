# Made by `grains plot`. Remake the figure with:  gnuplot fig25_stress_ratio_volumetric_strain.gp
# (reads the run's CSV files at the paths below; `gnuplot -e "outfile='x.png'" fig25_stress_ratio_volumetric_strain.gp` writes elsewhere)
if (!exists("outfile")) outfile = '/work/wt/triax/bench/results/triaxial/reduced/plots/fig25_stress_ratio_volumetric_strain.png'
set encoding utf8
set terminal pngcairo size 1000,900 enhanced font 'sans,11'
set output outfile
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set multiplot layout 2,1 title 'q/p and volumetric strain against axial strain (paper Fig. 25)' noenhanced
set xlabel 'axial strain ε_a (%)'
set ylabel 'q/p'
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using (100*($3)):($20) with lines lw 2 title 'triaxial.csv'
set xlabel 'axial strain ε_a (%)'
set ylabel 'volumetric strain ε_v (%)'
unset logscale y
set format y '% h'
plot '/work/wt/triax/bench/results/triaxial/reduced/spheres/triaxial.csv' skip 1 using (100*($3)):(100*($4)) with lines lw 2 title 'triaxial.csv'
unset multiplot
set output
