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
plot '../run/triaxial.csv' skip 1 using 1:($6) with lines lw 2 title 'sigma_xx_wall', \
     '../run/triaxial.csv' skip 1 using 1:($7) with lines lw 2 title 'sigma_yy_wall', \
     '../run/triaxial.csv' skip 1 using 1:($8) with lines lw 2 title 'sigma_zz_wall', \
     '../run/triaxial.csv' skip 1 using 1:($9) with lines lw 2 title 'p_wall', \
     '../run/triaxial.csv' skip 1 using 1:($10) with lines lw 2 title 'q_wall', \
     '../run/triaxial.csv' skip 1 using 1:($11) with lines lw 2 title 'q_over_p_wall'
set output
