# Made by `grains plot`. Remake the figure with:  gnuplot triaxial_mean_normal_force.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" triaxial_mean_normal_force.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'triaxial_mean_normal_force.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'triaxial: mean_normal_force' noenhanced
set xlabel 'time' noenhanced
set ylabel 'mean_normal_force' noenhanced
unset logscale y
set format y '% h'
plot '../run/triaxial.csv' skip 1 using 1:($21) with lines lw 2 title 'mean_normal_force'
set output
