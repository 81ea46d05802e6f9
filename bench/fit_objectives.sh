#!/usr/bin/env bash
# True RMS distance against time per objective and solver on real scans (bench/fit.md).
# Usage: bench/fit_objectives.sh [GRAINS] > table.md   (one thread per fit, --max-points 3000)
set -uo pipefail
G=${1:-build/bin/grains}
S=${SHARED:-../shared}/data/scans
echo "| scan | points | objective | solver | true RMS % r_eq(scan) | max % | time s | status |"
echo "|---|---|---|---|---|---|---|---|"
for f in ibois_stones_MIT/ibois_stone_A0_decimated500_mesh.ply ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply \
         ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply eesd_stones_GPL3/eesd_stone15_scan_pointcloud_normals.ply \
         geotaichi_GPL3/geotaichi_sand_250f_ascii.stl; do
  for o in radial distance inside-outside; do
    for s in ceres ipopt; do
      out=$("$G" fit "$S/$f" -o /tmp/bench_fit_obj.json -q --threads 1 --max-points 3000 --objective $o --solver $s 2>&1)
      rc=$?
      n=$(basename "$f")
      if [ $rc -eq 0 ]; then
        line=$(echo "$out" | grep " rms ")
        rms=$(echo "$line" | sed -E 's/.*\(([0-9.e+-]+) % of the scan.*/\1/')
        mx=$(echo "$line" | sed -E 's/.*max [0-9.e+-]+ \(([0-9.e+-]+) %\).*/\1/')
        t=$(echo "$line" | sed -E 's/.* ([0-9.e+-]+) s.*/\1/')
        pts=$(python3 -c "import json;print(json.load(open('/tmp/bench_fit_obj.json'))['particles'][0]['fit']['n_points'])")
        echo "| $n | $pts | $o | $s | $(printf %.2f $rms) | $(printf %.1f $mx) | $(printf %.2f $t) | ok |"
      else
        echo "| $n | | $o | $s | | | | failed (exit $rc): $(echo "$out" | grep -o 'implausible fit[^;]*' | head -1) |"
      fi
    done
  done
done
