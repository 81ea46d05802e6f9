#!/usr/bin/env bash
# Demo stage 40: a short DEM packing (grains run) of the grains the demo fitted. Uses the
# library of stage 30 (or 20) when there is one, else generated poly-superellipsoids; the
# grains are rescaled to 2-4 cm and dropped into a box, then plotted (grains plot) and the
# settled packing drawn with the grains' true shapes (grains render).
set -euo pipefail
: "${GRAINS:?}" "${OUT:?}" "${DEMO_ROOT:?}" "${DATA:?}"
lib=""
for d in "$DEMO_ROOT/30-library" "$DEMO_ROOT/20-fit"; do
  if [ -d "$d" ]; then
    cand=$(find "$d" -maxdepth 2 -name '*.json' -print0 | xargs -0 -r grep -l '"grains-library"' 2>/dev/null | head -n 1 || true)
    if [ -n "$cand" ]; then lib="$cand"; break; fi
  fi
done
if [ -n "$lib" ]; then
  echo "packing the grains of $lib"
  shape="library = \"$(realpath "$lib")\"
diameter = [0.02, 0.04]"
else
  echo "no library from earlier stages: packing generated poly-superellipsoids"
  shape='shape = { kind = "poly_superellipsoid", e1 = [0.5, 1.4], e2 = [0.5, 1.4], lx = 0.03, ly_ratio = [0.6, 1.0], lz_ratio = [0.5, 1.0], ex = [0.3, 0.7], ey = [0.3, 0.7], ez = [0.3, 0.7], diameter = [0.02, 0.04] }'
fi
# The scene is the shared template, its @SHAPE@ line replaced by the grains.
while IFS= read -r line; do
  if [ "$line" = "@SHAPE@" ]; then printf '%s\n' "$shape"; else printf '%s\n' "$line"; fi
done < "$DATA/scenes/packing_demo.toml.in" > "$OUT/packing.toml"
"$GRAINS" run "$OUT/packing.toml" -o "$OUT/run" --threads 2
"$GRAINS" plot "$OUT/run" -o "$OUT/plots" >/dev/null && echo "plots in $OUT/plots"
"$GRAINS" render "$OUT/run" -o "$OUT/packing.png" --color-by coordination
echo "packing outputs: $OUT/run (series.csv, coordination.csv, vtk/particles.pvd for ParaView)"
echo "packing picture: $OUT/packing.png (the last frame, coloured by coordination number)"
