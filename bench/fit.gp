# gnuplot -e "csv='bench/results/fit/fit.csv'; out='bench/results/fit/fit.png'" bench/fit.gp
set terminal pngcairo size 1000,600
set output out
set datafile separator ","
set logscale x
set logscale y
set xlabel "fit time per grain, s (solve + true-distance report)"
set ylabel "RMS true distance / equivalent radius"
set key outside right
set title "grains fit: accuracy against time"
syn(s) = strcol(1) eq "synthetic 1% noise" && strcol(3) eq s
plot csv using (syn("ceres") && $5 == 0 ? $6 : 1/0):9 with points pt 7 ps 1.5 title "synthetic, ceres (500..50000 pts)", \
     csv using (syn("ipopt") ? $6 : 1/0):9 with points pt 5 ps 1.5 title "synthetic, ipopt", \
     csv using (strcol(1) eq "synthetic 1% noise" && $5 > 0 ? $6 : 1/0):9 with points pt 9 ps 1.8 title "synthetic 50000, --max-points 1000/5000", \
     csv using (strcol(1) ne "synthetic 1% noise" && strcol(3) eq "ceres" ? $6 : 1/0):9 with points pt 11 ps 1.8 title "real scans, ceres", \
     csv using (strcol(1) ne "synthetic 1% noise" && strcol(3) eq "ipopt" ? $6 : 1/0):9 with points pt 13 ps 1.8 title "real scans, ipopt", \
     csv using ($5 == 0 && strcol(3) eq "ceres" && $4 < 1e-6 ? $6 : 1/0):9:2 with labels offset 0,1 font ",8" notitle
