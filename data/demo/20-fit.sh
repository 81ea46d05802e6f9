#!/usr/bin/env bash
# Stage 20: fit poly-superellipsoids to the project's synthetic scans (data/scans: known
# shapes, noise, a partial scan, outliers) and to a few real stones from ../shared/data
# when present; write the particle library, its CSV table, and the fitted grain E22 as an
# STL posed over its scan when `grains mesh --library` is available.
set -euo pipefail
"$GRAINS" fit "$DATA/scans" -o "$OUT/synthetic.json" -q
"$GRAINS" library export "$OUT/synthetic.json" -o "$OUT/synthetic.csv"
SHARED="$DATA/../../shared/data/scans"
if [ -d "$SHARED" ]; then
  "$GRAINS" fit "$SHARED/ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply" \
    "$SHARED/ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply" \
    "$SHARED/eesd_stones_GPL3/eesd_stone15_scan_pointcloud_normals.ply" \
    -o "$OUT/real.json" --max-points 3000 -q
  "$GRAINS" library export "$OUT/real.json" -o "$OUT/real.csv"
  if "$GRAINS" mesh --help 2>/dev/null | grep -q -- --library; then
    "$GRAINS" mesh --library "$OUT/real.json" --id ibois_stone_E22_lowres_mesh -o "$OUT/E22_fit.stl"
  fi
else
  echo "(../shared/data/scans not found: real stones skipped)"
fi
echo "stage 20: libraries and tables in $OUT"
