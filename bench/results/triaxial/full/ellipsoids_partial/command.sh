#!/bin/bash
# One of the paper's full triaxials (data/scenes/triaxial_$G.toml, G = ellipsoids | superellipsoids; binary GRAINS_BIN), one thread,
# pinned to core 1, nice 19. Resumes from full_$G/run/checkpoint.bin when it exists.
G=${G:?group}
cd /work/runs
# nice alone does not order processes across sessions (autogroup): lower this session's group too.
echo 19 > /proc/self/autogroup 2>/dev/null || true
args=(run data/scenes/triaxial_$G.toml -o full_$G/run --threads 1 --no-progress --set output.checkpoint_every=50000)
[ -f full_$G/run/checkpoint.bin ] && args+=(--resume full_$G/run/checkpoint.bin)
echo "start $(date -u) ${args[*]}" >> full_$G/parts.log
echo "binary ${GRAINS_BIN:-grains_6e3f25c}" >> full_$G/parts.log
OMP_NUM_THREADS=1 taskset -c 1 nice -n 19 /usr/bin/time -f "%U %S %e" -a -o full_$G/cpu.log timeout -s TERM ${1:-36000} ./${GRAINS_BIN:-grains_6e3f25c} "${args[@]}" >> full_$G/stdout.log 2>&1
echo "end $(date -u) rc=$?" >> full_$G/parts.log
