# Made by `grains plot`. Remake the figure with:  gnuplot fig26_normal_force_coordination.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" fig26_normal_force_coordination.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'fig26_normal_force_coordination.png'
set encoding utf8
set terminal pngcairo size 1000,900 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set multiplot layout 2,1 title 'mean normal force and coordination number against axial strain (paper Fig. 26)' noenhanced
set xlabel 'axial strain ε_a (%)'
set ylabel 'mean normal contact force (N)'
unset logscale y
set format y '% h'
plot '../spheres/triaxial.csv' skip 1 using (100*($3)):($21) with lines lw 2 title 'spheres', \
     '../ellipsoids/triaxial.csv' skip 1 using (100*($3)):($21) with lines lw 2 title 'ellipsoids', \
     '../superellipsoids/triaxial.csv' skip 1 using (100*($3)):($21) with lines lw 2 title 'superellipsoids', \
     '../poly/triaxial.csv' skip 1 using (100*($3)):($21) with lines lw 2 title 'poly'
set xlabel 'axial strain ε_a (%)'
set ylabel 'coordination number Z'
unset logscale y
set format y '% h'
plot '../spheres/triaxial.csv' skip 1 using (100*($3)):($22) with lines lw 2 title 'spheres', \
     '../ellipsoids/triaxial.csv' skip 1 using (100*($3)):($22) with lines lw 2 title 'ellipsoids', \
     '../superellipsoids/triaxial.csv' skip 1 using (100*($3)):($22) with lines lw 2 title 'superellipsoids', \
     '../poly/triaxial.csv' skip 1 using (100*($3)):($22) with lines lw 2 title 'poly'
unset multiplot
set output
