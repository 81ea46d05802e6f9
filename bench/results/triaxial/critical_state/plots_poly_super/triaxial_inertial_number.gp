# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_inertial_number.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" triaxial_inertial_number.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'triaxial_inertial_number.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: inertial_number' noenhanced
set xlabel 'time' noenhanced
set ylabel 'inertial_number' noenhanced
unset logscale y
set format y '% h'
plot '../poly/triaxial.csv' skip 1 using 1:($24) with lines lw 2 title 'poly: inertial_number', \
     '../poly_seed63/triaxial.csv' skip 1 using 1:($24) with lines lw 2 title 'poly_seed63: inertial_number', \
     '../poly_cf0.02/triaxial.csv' skip 1 using 1:($24) with lines lw 2 title 'poly_cf0.02: inertial_number', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($24) with lines lw 2 title 'superellipsoids: inertial_number', \
     '../superellipsoids_seed63/triaxial.csv' skip 1 using 1:($24) with lines lw 2 title 'superellipsoids_seed63: inertial_number'
set output
