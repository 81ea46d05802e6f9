# Made by `grains plot`. Remake the figure with:  gnuplot series_stress.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" series_stress.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'series_stress.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'series: stress' noenhanced
set xlabel 'time' noenhanced
set ylabel 'stress' noenhanced
unset logscale y
set format y '% h'
plot '../spheres/series.csv' skip 1 using 1:($14) with lines lw 2 title 'spheres: contact_pressure', \
     '../ellipsoids/series.csv' skip 1 using 1:($14) with lines lw 2 title 'ellipsoids: contact_pressure', \
     '../superellipsoids/series.csv' skip 1 using 1:($14) with lines lw 2 title 'superellipsoids: contact_pressure', \
     '../poly/series.csv' skip 1 using 1:($14) with lines lw 2 title 'poly: contact_pressure', \
     '../spheres/series.csv' skip 1 using 1:($15) with lines lw 2 title 'spheres: contact_deviatoric', \
     '../ellipsoids/series.csv' skip 1 using 1:($15) with lines lw 2 title 'ellipsoids: contact_deviatoric', \
     '../superellipsoids/series.csv' skip 1 using 1:($15) with lines lw 2 title 'superellipsoids: contact_deviatoric', \
     '../poly/series.csv' skip 1 using 1:($15) with lines lw 2 title 'poly: contact_deviatoric', \
     '../spheres/series.csv' skip 1 using 1:($17) with lines lw 2 title 'spheres: wall_x-_stress', \
     '../ellipsoids/series.csv' skip 1 using 1:($17) with lines lw 2 title 'ellipsoids: wall_x-_stress', \
     '../superellipsoids/series.csv' skip 1 using 1:($17) with lines lw 2 title 'superellipsoids: wall_x-_stress', \
     '../poly/series.csv' skip 1 using 1:($17) with lines lw 2 title 'poly: wall_x-_stress', \
     '../spheres/series.csv' skip 1 using 1:($19) with lines lw 2 title 'spheres: wall_x+_stress', \
     '../ellipsoids/series.csv' skip 1 using 1:($19) with lines lw 2 title 'ellipsoids: wall_x+_stress', \
     '../superellipsoids/series.csv' skip 1 using 1:($19) with lines lw 2 title 'superellipsoids: wall_x+_stress', \
     '../poly/series.csv' skip 1 using 1:($19) with lines lw 2 title 'poly: wall_x+_stress', \
     '../spheres/series.csv' skip 1 using 1:($21) with lines lw 2 title 'spheres: wall_y-_stress', \
     '../ellipsoids/series.csv' skip 1 using 1:($21) with lines lw 2 title 'ellipsoids: wall_y-_stress', \
     '../superellipsoids/series.csv' skip 1 using 1:($21) with lines lw 2 title 'superellipsoids: wall_y-_stress', \
     '../poly/series.csv' skip 1 using 1:($21) with lines lw 2 title 'poly: wall_y-_stress', \
     '../spheres/series.csv' skip 1 using 1:($23) with lines lw 2 title 'spheres: wall_y+_stress', \
     '../ellipsoids/series.csv' skip 1 using 1:($23) with lines lw 2 title 'ellipsoids: wall_y+_stress', \
     '../superellipsoids/series.csv' skip 1 using 1:($23) with lines lw 2 title 'superellipsoids: wall_y+_stress', \
     '../poly/series.csv' skip 1 using 1:($23) with lines lw 2 title 'poly: wall_y+_stress', \
     '../spheres/series.csv' skip 1 using 1:($25) with lines lw 2 title 'spheres: wall_z-_stress', \
     '../ellipsoids/series.csv' skip 1 using 1:($25) with lines lw 2 title 'ellipsoids: wall_z-_stress', \
     '../superellipsoids/series.csv' skip 1 using 1:($25) with lines lw 2 title 'superellipsoids: wall_z-_stress', \
     '../poly/series.csv' skip 1 using 1:($25) with lines lw 2 title 'poly: wall_z-_stress', \
     '../spheres/series.csv' skip 1 using 1:($27) with lines lw 2 title 'spheres: wall_z+_stress', \
     '../ellipsoids/series.csv' skip 1 using 1:($27) with lines lw 2 title 'ellipsoids: wall_z+_stress', \
     '../superellipsoids/series.csv' skip 1 using 1:($27) with lines lw 2 title 'superellipsoids: wall_z+_stress', \
     '../poly/series.csv' skip 1 using 1:($27) with lines lw 2 title 'poly: wall_z+_stress'
set output
