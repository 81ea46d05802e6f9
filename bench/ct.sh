#!/usr/bin/env bash
# bench/ct.md: recovered-shape accuracy against voxels per diameter, and time and memory of
# `grains ct` per grain. Usage: bash bench/ct.sh [BUILD] [OUT]  (defaults build, build/bench-ct)
# Writes bench/results/ct/accuracy.csv and bench/results/ct/timing.csv.
set -euo pipefail
BUILD=${1:-build}
OUT=${2:-$BUILD/bench-ct}
G="$BUILD/bin/grains"
RES="$(dirname "$0")/results/ct"
mkdir -p "$OUT" "$RES"
acc="$RES/accuracy.csv"
echo "vpd,seed,grains,matched,vol_err_mean,vol_err_p90,vol_err_max,centre_err_mean,centre_err_max,axis_deg_median,axis_deg_max,iou_mean,iou_min,ct_seconds" > "$acc"
for vpd in 10 15 20 30 40; do
  dims=$((4 * vpd))
  for seed in 1 2; do
    base="$OUT/s${vpd}_${seed}"
    "$G" ct-synth -o "$base.nrrd" --truth "$base.truth.json" --dims "$dims" --voxels-per-diameter "$vpd" \
      --grains 8 --touching 0.5 --seed "$seed" --gzip > /dev/null
    "$G" ct "$base.nrrd" -o "$base.fit.json" -q --threads 2 > "$base.log"
    secs=$(/usr/bin/python3 -c "import json;print(json.load(open('$base.fit.json'))['info']['seconds'])")
    "$G" ct-score "$base.truth.json" "$base.fit.json" > "$base.score.json"
    /usr/bin/python3 - "$base.score.json" "$vpd" "$seed" "$secs" >> "$acc" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
v, c, a, i = s["abs_volume_error"], s["centre_error_over_d"], s["axis_error_deg"], s["iou"]
a = a or {"median": float("nan"), "max": float("nan")}
print(",".join(str(x) for x in [sys.argv[2], sys.argv[3], s["truth_grains"], s["matched"], v["mean"], v["p90"], v["max"],
      c["mean"], c["max"], a["median"], a["max"], i["mean"], i["min"], sys.argv[4]]))
PY
  done
done

# Time and memory: one specimen at 20 voxels per diameter holding as many grains as fit.
tim="$RES/timing.csv"
echo "vpd,dims,grains,fitted,threads,wall_s,ct_seconds,max_rss_mib,volume_mib" > "$tim"
for dims in 120 200; do
  base="$OUT/t${dims}"
  "$G" ct-synth -o "$base.nrrd" --truth "$base.truth.json" --dims "$dims" --voxels-per-diameter 20 \
    --touching 0.5 --seed 7 --gzip > /dev/null
  /usr/bin/time -f "%e %M" -o "$base.time" "$G" ct "$base.nrrd" -o "$base.fit.json" -q --threads 2 > "$base.log"
  read -r wall rss < "$base.time"
  /usr/bin/python3 - "$base" "$dims" "$wall" "$rss" >> "$tim" <<'PY'
import json, sys
base, dims, wall, rss = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
info = json.load(open(base + ".fit.json"))["info"]
truth = json.load(open(base + ".truth.json"))
print(",".join(str(x) for x in [20, dims, len(truth["particles"]), info["fitted"], 2, wall, info["seconds"],
      round(rss / 1024, 1), round(dims ** 3 * 4 / 2 ** 20, 1)]))
PY
done
cat "$acc" "$tim"
