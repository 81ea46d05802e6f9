# Loose and dense specimens prepared with target_void_ratio (bench/triaxial/density.sh),
# sheared drained: void ratio, q/p and volumetric strain against axial strain.
# Run from the repository root:  gnuplot -e "group='spheres'" bench/triaxial/density.gp
if (!exists("group")) group = "spheres"
dir = "bench/results/triaxial/density/" . group
set terminal pngcairo size 1400,450 font ",10" noenhanced
set output dir . "/density.png"
set datafile separator ","
set key autotitle columnhead
runs = system("ls -d " . dir . "/e_*/ | xargs -n1 basename")
set multiplot layout 1,3 title "500 " . group . ", 100 kPa, drained, 0.01/s: specimens prepared at the void ratios e0 (target_void_ratio)"
set xlabel "axial strain (%)"
set title "void ratio"; set ylabel "e"
plot for [r in runs] dir . "/" . r . "/triaxial.csv" every ::1 using (100*$3):5 with lines lw 2 title "target e0 = " . r[3:]
set title "stress ratio (contact stress)"; set ylabel "q/p"
plot for [r in runs] dir . "/" . r . "/triaxial.csv" every ::1 using (100*$3):20 with lines lw 1.5 title "target e0 = " . r[3:]
set title "volumetric strain (< 0: dilation)"; set ylabel "eps_v (%)"
plot for [r in runs] dir . "/" . r . "/triaxial.csv" every ::1 using (100*$3):(100*$4) with lines lw 2 title "target e0 = " . r[3:]
unset multiplot
