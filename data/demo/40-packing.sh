#!/usr/bin/env bash
# Demo stage 40: a short DEM packing (grains run) of the grains the demo fitted. Uses the
# library of stage 30 (or 20) when there is one, else generated poly-superellipsoids; the
# grains are rescaled to 2-4 cm and dropped into a box, then plotted (grains plot) and the
# settled packing drawn with the grains' true shapes (grains render).
set -euo pipefail
: "${GRAINS:?}" "${OUT:?}" "${DEMO_ROOT:?}"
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
cat > "$OUT/packing.toml" <<TOML
# Written by data/demo/40-packing.sh. Keys: docs/scene.md.
[domain]
min = [0, 0, 0]
max = [0.25, 0.25, 0.6]
[time]
dt = "auto"
[[materials]]
name = "grain"
density = 2650
kn = 2e4
kt = 1.4e4
friction = 0.3
[[materials]]
name = "wall"
kn = 2e5
kt = 1.4e5
friction = 0.0
[[walls]]
type = "box"
min = [0, 0, 0]
max = [0.25, 0.25, 0.6]
material = "wall"
[[particles]]
material = "grain"
placement = "random"
count = 150
seed = 4
$shape
[[effects]]
type = "gravity"
[[effects]]
type = "local_damping"
alpha = 0.3
[[stages]]
name = "settle"
stop = { time = 0.6, kinetic_energy_below = 1e-6, check_every = 200 }
[output]
csv_every = 100
vtk_every = 1000
progress = true
TOML
"$GRAINS" run "$OUT/packing.toml" -o "$OUT/run" --threads 2
"$GRAINS" plot "$OUT/run" -o "$OUT/plots" >/dev/null && echo "plots in $OUT/plots"
"$GRAINS" render "$OUT/run" -o "$OUT/packing.png" --color-by coordination
echo "packing outputs: $OUT/run (series.csv, coordination.csv, vtk/particles.pvd for ParaView)"
echo "packing picture: $OUT/packing.png (the last frame, coloured by coordination number)"
