#!/usr/bin/env bash
# bench/ct.md "512^3": a 512^3 specimen of 2000 grains at 20 voxels per diameter, `grains ct`
# on 2 threads under /usr/bin/time -v, scored against its truth.
# Usage: bash bench/ct512.sh [GRAINS] [OUT]
set -euo pipefail
G=${1:-build/bin/grains}
OUT=${2:-/tmp/bench-ct512}
mkdir -p "$OUT"
"$G" ct-synth -o "$OUT/s512.nrrd" --truth "$OUT/s512.truth.json" --dims 512 --voxels-per-diameter 20 \
  --grains 2000 --attempts 20000 --touching 0.5 --seed 7
/usr/bin/time -v "$G" ct "$OUT/s512.nrrd" -o "$OUT/s512.fit.json" -q --threads 2 2> "$OUT/ct.time"
grep -E "User time|System time|Elapsed|Maximum resident" "$OUT/ct.time"
"$G" ct-score "$OUT/s512.truth.json" "$OUT/s512.fit.json"
