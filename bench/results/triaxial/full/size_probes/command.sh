#!/bin/bash
# Full-size (5000-grain) ellipsoid and superellipsoid triaxial scenes: generation and
# consolidation, then the shear rate from a resumed run (one thread, core 1).
cd /work/runs
B=./grains_2d65652
for g in ellipsoids superellipsoids; do
  mkdir -p full_$g
  OMP_NUM_THREADS=1 taskset -c 1 /usr/bin/time -f "%U %S %e" -o full_$g/cpu_prep.log timeout -s TERM ${PREP:-540} $B run data/scenes/triaxial_$g.toml -o full_$g/run --threads 1 --no-progress --set output.checkpoint_every=50000 > full_$g/prep.stdout 2>&1
  cp full_$g/run/checkpoint.bin full_$g/after_prep.bin
  OMP_NUM_THREADS=1 taskset -c 1 /usr/bin/time -f "%U %S %e" -o full_$g/cpu_shear.log timeout -s TERM ${SHEAR:-150} $B run data/scenes/triaxial_$g.toml -o full_$g/run --threads 1 --no-progress --set output.checkpoint_every=50000 --resume full_$g/run/checkpoint.bin > full_$g/shear.stdout 2>&1
done
echo done > probe_full.done
