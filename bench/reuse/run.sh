#!/bin/bash
# Support reuse: accuracy against time on two settled packings (bench/contact.md, "Support
# reuse"). Run from the repository root after building grains and bench_support_reuse:
#   cmake --build build -j2 --target grains bench_support_reuse && bash bench/reuse/run.sh [steps]
# Settles each scene once (kept in build/reuse/), then runs the bench on one core and plots.
set -euo pipefail
steps=${1:-3000}
core=${CORE:-1}  # the core to pin the bench to (CORE=0 bash ... to choose another)
out=bench/results/contact
[ -x build/bin/grains ] && [ -x build/bin/bench_support_reuse ] || { echo "build grains and bench_support_reuse first" >&2; exit 2; }
work=build/reuse
mkdir -p "$out" "$work"
for s in poly_e05 poly_mixed; do
  if [ ! -f "$work/$s/checkpoint.bin" ]; then
    build/bin/grains run bench/reuse/$s.toml --threads 1 --no-progress -o "$work/$s" > "$work/$s.settle.log"
  fi
  CSV="$out/reuse_$s.csv" taskset -c "$core" build/bin/bench_support_reuse bench/reuse/$s.toml "$work/$s/checkpoint.bin" "$steps" \
    0 1e-6 1e-5 1e-4 1e-3 1e-2 | tee "$out/reuse_$s.txt"
done
gnuplot -e "dir='$out'" bench/reuse/reuse.gp
