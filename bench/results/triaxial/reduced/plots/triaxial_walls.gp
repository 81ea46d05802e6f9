# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_walls.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" triaxial_walls.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'triaxial_walls.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: wall position' noenhanced
set xlabel 'time' noenhanced
set ylabel 'wall position' noenhanced
set logscale y
set format y '%.0e'
plot '../spheres/triaxial.csv' skip 1 using 1:($6) with lines lw 2 title 'spheres: sigma_xx_wall', \
     '../ellipsoids/triaxial.csv' skip 1 using 1:($6) with lines lw 2 title 'ellipsoids: sigma_xx_wall', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($6) with lines lw 2 title 'superellipsoids: sigma_xx_wall', \
     '../poly/triaxial.csv' skip 1 using 1:($6) with lines lw 2 title 'poly: sigma_xx_wall', \
     '../spheres/triaxial.csv' skip 1 using 1:($7) with lines lw 2 title 'spheres: sigma_yy_wall', \
     '../ellipsoids/triaxial.csv' skip 1 using 1:($7) with lines lw 2 title 'ellipsoids: sigma_yy_wall', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($7) with lines lw 2 title 'superellipsoids: sigma_yy_wall', \
     '../poly/triaxial.csv' skip 1 using 1:($7) with lines lw 2 title 'poly: sigma_yy_wall', \
     '../spheres/triaxial.csv' skip 1 using 1:($8) with lines lw 2 title 'spheres: sigma_zz_wall', \
     '../ellipsoids/triaxial.csv' skip 1 using 1:($8) with lines lw 2 title 'ellipsoids: sigma_zz_wall', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($8) with lines lw 2 title 'superellipsoids: sigma_zz_wall', \
     '../poly/triaxial.csv' skip 1 using 1:($8) with lines lw 2 title 'poly: sigma_zz_wall', \
     '../spheres/triaxial.csv' skip 1 using 1:($9) with lines lw 2 title 'spheres: p_wall', \
     '../ellipsoids/triaxial.csv' skip 1 using 1:($9) with lines lw 2 title 'ellipsoids: p_wall', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($9) with lines lw 2 title 'superellipsoids: p_wall', \
     '../poly/triaxial.csv' skip 1 using 1:($9) with lines lw 2 title 'poly: p_wall', \
     '../spheres/triaxial.csv' skip 1 using 1:($10) with lines lw 2 title 'spheres: q_wall', \
     '../ellipsoids/triaxial.csv' skip 1 using 1:($10) with lines lw 2 title 'ellipsoids: q_wall', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($10) with lines lw 2 title 'superellipsoids: q_wall', \
     '../poly/triaxial.csv' skip 1 using 1:($10) with lines lw 2 title 'poly: q_wall', \
     '../spheres/triaxial.csv' skip 1 using 1:($11) with lines lw 2 title 'spheres: q_over_p_wall', \
     '../ellipsoids/triaxial.csv' skip 1 using 1:($11) with lines lw 2 title 'ellipsoids: q_over_p_wall', \
     '../superellipsoids/triaxial.csv' skip 1 using 1:($11) with lines lw 2 title 'superellipsoids: q_over_p_wall', \
     '../poly/triaxial.csv' skip 1 using 1:($11) with lines lw 2 title 'poly: q_over_p_wall'
set output
