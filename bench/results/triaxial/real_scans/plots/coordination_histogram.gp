# Made by `grains plot`. Remake the figure with:  gnuplot coordination_histogram.gp
# (from any folder: the CSV paths below are relative to this script's folder, which the
# script changes into after opening its output; `gnuplot -e "outfile='x.png'" coordination_histogram.gp` writes elsewhere, relative to where gnuplot was started)
gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))
gp_here = exists("ARG0") ? gp_dir(ARG0) : ''
if (!exists("outfile")) outfile = gp_here . 'coordination_histogram.png'
set encoding utf8
set terminal pngcairo size 1000,650 enhanced font 'sans,11'
set output outfile
if (gp_here ne '') cd gp_here
set datafile separator ','
set datafile commentschars '#'
set grid
set key outside right top noenhanced
set title 'coordination: distribution per stage' noenhanced
set xlabel 'coordination' noenhanced
set ylabel 'fraction' noenhanced
unset logscale y
set format y '% h'
plot '../run/coordination.csv' skip 1 using 1:(($2)==0 ? ($4) : 1/0) with linespoints lw 2 pt 7 title 'stage 0', \
     '../run/coordination.csv' skip 1 using 1:(($2)==1 ? ($4) : 1/0) with linespoints lw 2 pt 7 title 'stage 1', \
     '../run/coordination.csv' skip 1 using 1:(($2)==2 ? ($4) : 1/0) with linespoints lw 2 pt 7 title 'stage 2'
set output
