#!/bin/bash
# The paper's full poly-superellipsoid triaxial (data/scenes/triaxial_poly.toml; binary GRAINS_BIN, first part grains_6e3f25c), one thread,
# pinned to core 0, nice 19. Resumes from full_poly/checkpoint.bin when it exists.
cd /work/runs
# nice alone does not order processes across sessions (autogroup): lower this session's group too.
echo 19 > /proc/self/autogroup 2>/dev/null || true
args=(run data/scenes/triaxial_poly.toml -o full_poly/run --threads 1 --no-progress --set output.checkpoint_every=50000)
[ -f full_poly/run/checkpoint.bin ] && args+=(--resume full_poly/run/checkpoint.bin)
echo "start $(date -u) ${args[*]}" >> full_poly/parts.log
echo "binary ${GRAINS_BIN:-grains_6e3f25c}" >> full_poly/parts.log
OMP_NUM_THREADS=1 taskset -c 0 nice -n 19 /usr/bin/time -f "%U %S %e" -a -o full_poly/cpu.log timeout -s TERM ${1:-36000} ./${GRAINS_BIN:-grains_6e3f25c} "${args[@]}" >> full_poly/stdout.log 2>&1
echo "end $(date -u) rc=$?" >> full_poly/parts.log
