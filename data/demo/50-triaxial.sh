#!/usr/bin/env bash
# Demo stage 50: a SHORT triaxial test on the grains the demo fitted from the real scans.
# The library is the first grains-library JSON of an earlier stage (30-library, else
# 20-fit); without one, this stage fits two small scans itself (else generated grains). Grains are rescaled to
# Ottawa 20-30 sizes (0.60-0.85 mm), generated at 0.6 scale and grown, consolidated at
# 100 kPa, sheared drained to 2 % axial strain; then `grains plot` draws the paper's Fig. 25/26
# and `grains render` the sheared sample (true grain shapes, the box walls).
# Env (set by data/demo/run.sh): GRAINS, OUT, DEMO_ROOT, DATA.
set -euo pipefail
: "${GRAINS:?}" "${OUT:?}" "${DEMO_ROOT:?}" "${DATA:?}"
lib=""
for d in "$DEMO_ROOT"/20-fit "$DEMO_ROOT"/30-library; do
  for f in "$d"/*.json; do
    [ -f "$f" ] && grep -q '"grains-library"' "$f" && { lib=$f; break 2; }
  done
done
if [ -z "$lib" ]; then
  scans=$(realpath -m "$DATA/../../shared/data/scans")
  echo "no fitted library from an earlier stage: fitting two small scans of $scans"
  if "$GRAINS" fit "$scans/eesd_stones_GPL3/eesd_test_stone_768f_ascii.stl" \
       "$scans/geotaichi_GPL3/geotaichi_sand_250f_ascii.stl" -o "$OUT/fitted.json" -q; then
    lib="$OUT/fitted.json"
  fi
fi
# VTK frames at the stage starts and ends only (vtk_every beyond the run's steps): the
# picture needs the last; frames during the shear would cost time and disk.
frames='s/^vtk_every = 0$/vtk_every = 100000000/'
if [ -n "$lib" ]; then
  echo "triaxial test on the grains of $lib"
  sed -e "$frames" -e "s|@LIBRARY@|$(realpath "$lib")|" "$DATA/scenes/triaxial_demo.toml.in" > "$OUT/triaxial_demo.toml"
else
  echo "no library: triaxial test on generated poly-superellipsoids (Table 2 ranges)"
  sed -e "$frames" -e '/^pick = /d' -e '/^diameter = /d' \
      -e 's|^library = .*|shape = { kind = "poly_superellipsoid", e1 = [0.5, 1.4], e2 = [0.5, 1.4], lx = 1e-3, ly_ratio = [1.0, 1.5], lz_ratio = [1.0, 1.5], ex = [0.25, 0.75], ey = [0.25, 0.75], ez = [0.25, 0.75], diameter = [6.0e-4, 8.5e-4] }|' \
      "$DATA/scenes/triaxial_demo.toml.in" > "$OUT/triaxial_demo.toml"
fi
"$GRAINS" run "$OUT/triaxial_demo.toml" -o "$OUT/run" --no-progress
"$GRAINS" plot "$OUT/run" -o "$OUT/plots"
"$GRAINS" render "$OUT/run" -o "$OUT/triaxial.png" --color-by velocity
echo "triaxial run -> $OUT/run (triaxial.csv, series.csv, log.txt); plots -> $OUT/plots"
echo "triaxial picture: $OUT/triaxial.png (the last frame, coloured by speed)"
