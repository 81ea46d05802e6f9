#!/usr/bin/env bash
# bench/fit.md "Big clouds": time (CPU seconds of the whole `grains fit`, one thread), peak
# RSS and the reported true RMS of a noiseless sphere and a 1 %-noise poly-superellipsoid
# against the point count. Usage: bash bench/fit_big.sh [GRAINS] [OUT]
set -euo pipefail
G=${1:-build/bin/grains}
OUT=${2:-/tmp/bench-fit-big}
mkdir -p "$OUT"
shape=1.6,1.1,0.9,0.7,0.5,0.4,0.7,1.2
"$G" sample --shape 1,1,1,1,1,1,1,1 -n 1000000 -o "$OUT/sphere1e6.ply" > /dev/null
for n in 100000 300000 1000000; do
  "$G" sample --shape $shape --noise 0.01 --random-rotation -n $n -o "$OUT/pse$n.ply" > /dev/null
done
echo "| cloud | points | solve points | CPU s (user+sys) | max RSS MB | true RMS | true RMS % r_eq(scan) | max % |"
echo "|---|---|---|---|---|---|---|---|"
for f in sphere1e6 pse100000 pse300000 pse1000000; do
  /usr/bin/time -f "%U %S %M" -o "$OUT/$f.time" "$G" fit "$OUT/$f.ply" -o "$OUT/$f.json" --threads 1 -q > /dev/null
  read -r u s m < "$OUT/$f.time"
  /usr/bin/python3 - "$OUT/$f.json" "$f" "$u" "$s" "$m" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["particles"][0]["fit"]
print(f"| {sys.argv[2]} | {p['n_points']} | {p['solve_points']} | {float(sys.argv[3]) + float(sys.argv[4]):.2f} | "
      f"{int(sys.argv[5]) / 1000:.0f} | {p['rms_distance']:.4g} | {100 * p['rms_relative']:.3f} | {100 * p['max_relative']:.2f} |")
PY
done
