#!/usr/bin/env bash
# Stage 30: random particle libraries like the seed paper's triaxial specimens (Table 2
# shapes, Ottawa 20-30 sizes, Fig. 23), one resampled from the fitted real stones of stage
# 20, and their CSV tables.
set -euo pipefail
"$GRAINS" library generate --preset table2-poly --gsd "$DATA/gsd/ottawa_20_30.csv" -n 500 --seed 1 \
  -o "$OUT/ottawa_poly.json"
"$GRAINS" library export "$OUT/ottawa_poly.json" -o "$OUT/ottawa_poly.csv"
"$GRAINS" library generate --preset table2-sphere --gsd "$DATA/gsd/ottawa_20_30.csv" -n 500 --seed 1 \
  -o "$OUT/ottawa_spheres.json"
if [ -f "$DEMO_ROOT/20-fit/real.json" ]; then
  # AAA and E22 are one stone at two resolutions (../shared/data README): keep the finer E22.
  "$GRAINS" library generate --from "$DEMO_ROOT/20-fit/real.json" --gsd "$DATA/gsd/ottawa_20_30.csv" -n 200 \
    --seed 2 --exclude ibois_stone_AAA_lowres_mesh -o "$OUT/resampled_stones.json"
  "$GRAINS" library export "$OUT/resampled_stones.json" -o "$OUT/resampled_stones.csv"
fi
echo "stage 30: libraries and tables in $OUT"
