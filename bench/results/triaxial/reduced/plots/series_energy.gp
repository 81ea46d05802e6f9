# Made by `grains plot`. Remake the figure with:  gnuplot series_energy.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" series_energy.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'series_energy.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'series: energy' noenhanced
set xlabel 'time' noenhanced
set ylabel 'energy' noenhanced
unset logscale y
set format y '% h'
plot '../spheres/series.csv' skip 1 using 1:($4) with lines lw 2 title 'spheres: kinetic_translational', \
     '../ellipsoids/series.csv' skip 1 using 1:($4) with lines lw 2 title 'ellipsoids: kinetic_translational', \
     '../superellipsoids/series.csv' skip 1 using 1:($4) with lines lw 2 title 'superellipsoids: kinetic_translational', \
     '../poly/series.csv' skip 1 using 1:($4) with lines lw 2 title 'poly: kinetic_translational', \
     '../spheres/series.csv' skip 1 using 1:($5) with lines lw 2 title 'spheres: kinetic_rotational', \
     '../ellipsoids/series.csv' skip 1 using 1:($5) with lines lw 2 title 'ellipsoids: kinetic_rotational', \
     '../superellipsoids/series.csv' skip 1 using 1:($5) with lines lw 2 title 'superellipsoids: kinetic_rotational', \
     '../poly/series.csv' skip 1 using 1:($5) with lines lw 2 title 'poly: kinetic_rotational', \
     '../spheres/series.csv' skip 1 using 1:($6) with lines lw 2 title 'spheres: kinetic_total', \
     '../ellipsoids/series.csv' skip 1 using 1:($6) with lines lw 2 title 'ellipsoids: kinetic_total', \
     '../superellipsoids/series.csv' skip 1 using 1:($6) with lines lw 2 title 'superellipsoids: kinetic_total', \
     '../poly/series.csv' skip 1 using 1:($6) with lines lw 2 title 'poly: kinetic_total', \
     '../spheres/series.csv' skip 1 using 1:($7) with lines lw 2 title 'spheres: potential', \
     '../ellipsoids/series.csv' skip 1 using 1:($7) with lines lw 2 title 'ellipsoids: potential', \
     '../superellipsoids/series.csv' skip 1 using 1:($7) with lines lw 2 title 'superellipsoids: potential', \
     '../poly/series.csv' skip 1 using 1:($7) with lines lw 2 title 'poly: potential', \
     '../spheres/series.csv' skip 1 using 1:($8) with lines lw 2 title 'spheres: elastic_energy', \
     '../ellipsoids/series.csv' skip 1 using 1:($8) with lines lw 2 title 'ellipsoids: elastic_energy', \
     '../superellipsoids/series.csv' skip 1 using 1:($8) with lines lw 2 title 'superellipsoids: elastic_energy', \
     '../poly/series.csv' skip 1 using 1:($8) with lines lw 2 title 'poly: elastic_energy', \
     '../spheres/series.csv' skip 1 using 1:($9) with lines lw 2 title 'spheres: total_energy', \
     '../ellipsoids/series.csv' skip 1 using 1:($9) with lines lw 2 title 'ellipsoids: total_energy', \
     '../superellipsoids/series.csv' skip 1 using 1:($9) with lines lw 2 title 'superellipsoids: total_energy', \
     '../poly/series.csv' skip 1 using 1:($9) with lines lw 2 title 'poly: total_energy'
set output
