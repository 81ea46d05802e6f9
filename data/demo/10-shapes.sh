#!/usr/bin/env bash
# Demo stage 10: the geometry of a few shapes. For each: `grains props` (JSON: closed-form
# mass properties, exact bounds, surface area) and `grains mesh` in STL, PLY and OBJ.
# Env (set by data/demo/run.sh): GRAINS (binary), OUT (this stage's folder).
set -euo pipefail
: "${GRAINS:?}" "${OUT:?}"
# name | rx+,rx-,ry+,ry-,rz+,rz-,e1,e2
shapes=(
  "sphere|1,1,1,1,1,1,1,1"
  "blocky-superellipsoid|1,1,0.7,0.7,0.5,0.5,0.2,0.2"
  "sharp-superellipsoid|1,1,0.7,0.7,0.5,0.5,1.8,1.8"
  "paper-fig2-poly-superellipsoid|1.0,0.5,0.5,2.5,0.5,1.7,1,1"
  "reference-poly-superellipsoid|1.0,0.5,0.5,2.5,0.5,1.7,0.6,1.4"
)
for entry in "${shapes[@]}"; do
  name=${entry%%|*}
  shape=${entry#*|}
  "$GRAINS" props --shape "$shape" > "$OUT/$name.props.json.tmp"
  mv "$OUT/$name.props.json.tmp" "$OUT/$name.props.json"
  echo "$name: properties -> $OUT/$name.props.json"
  for ext in stl ply obj; do
    "$GRAINS" mesh --shape "$shape" --resolution 32 -o "$OUT/$name.$ext" > /dev/null
    echo "$name: mesh -> $OUT/$name.$ext"
  done
done
