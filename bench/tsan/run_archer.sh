#!/bin/sh
# ThreadSanitizer on the DEM's parallel loops with clang + LLVM libomp + archer (which
# supplies OpenMP's fork/join/barrier semantics to TSAN, so that only real races remain).
# Compiles libshape's shape + contact and libdem's step into one binary with the driver.
#   sh bench/tsan/run_archer.sh [OUT_DIR]        (about 3 min on 2 cores)
set -e
R=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-/tmp/grains-archer}
LLVM=/usr/lib/llvm-14/lib
mkdir -p "$OUT"
SRCS="$(ls "$R"/libshape/src/shape/*.cpp "$R"/libshape/src/contact/*.cpp)"
for f in world contacts broad_phase particles contact_law measure mesh_wall stage effects/gravity; do
  SRCS="$SRCS $R/libdem/src/dem/$f.cpp"
done
SRCS="$SRCS $R/bench/tsan/archer_driver.cpp"
FLAGS="-std=c++20 -O1 -g -fsanitize=thread -fopenmp=libomp -I$R/libshape/include -I$R/libdem/include -I$R/libdem/src -I$R/libshape/src -isystem /usr/include/eigen3"
echo "$SRCS" | tr ' ' '\n' | grep . | xargs -P2 -I{} sh -c 'clang++ '"$FLAGS"' -c {} -o '"$OUT"'/$(echo {} | md5sum | cut -c1-12).o'
clang++ -fsanitize=thread -fopenmp=libomp "$OUT"/*.o -o "$OUT/driver" -L$LLVM -Wl,-rpath,$LLVM
OMP_NUM_THREADS=2 OMP_TOOL_LIBRARIES=$LLVM/libarcher.so TSAN_OPTIONS="halt_on_error=0" \
  "$OUT/driver" > "$OUT/run.log" 2>&1 || true
echo "reports: $(grep -c 'WARNING: ThreadSanitizer' "$OUT/run.log")  (log: $OUT/run.log)"
# Reports whose racing accesses (frame #0/#1) lie in grains code rather than in libomp:
awk '/^  (Read|Write|Atomic|Previous)/{s=1; next} s&&/#[01] /{if($0 ~ /grains::|\/(libdem|libshape)\//) g=1} /#2 /{s=0} /^SUMMARY/{if(g)n++; g=0} END{print "reports in grains code: " n+0}' "$OUT/run.log"
