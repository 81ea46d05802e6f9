#!/usr/bin/env bash
# Demo stage 60: from a CT specimen to its digital twin. A small synthetic labelled volume of
# known grains (grains ct-synth: 72^3 voxels of 40 um, grains of 16 voxels ~ 0.64 mm across,
# each placed touching another, blurred and noisy as a scan), every grain fitted into a
# library with its pose in the specimen frame (grains ct) and scored against the truth
# (grains ct-score); then the twin: the grains at their scanned poses, the box walls around
# them, the fitting overlaps relaxed, consolidated at 100 kPa and sheared drained to 2 %
# axial strain (data/scenes/twin_demo.toml.in), plotted (grains plot: the seed's Fig. 25/26)
# and drawn (grains render). The generator places grains one by one, so the specimen is
# loose (void ratio about 5) and consolidation compresses it a lot; a scanned sand is dense.
# Env (set by data/demo/run.sh): GRAINS, OUT, DATA.
set -euo pipefail
: "${GRAINS:?}" "${OUT:?}" "${DATA:?}"
"$GRAINS" ct-synth -o "$OUT/specimen.nrrd" --truth "$OUT/truth.json" --dims 72 --voxels-per-diameter 16 \
  --voxel-size 4e-5 --touching 1 --seed 6 --gzip
"$GRAINS" ct "$OUT/specimen.nrrd" -o "$OUT/specimen.json" --threads 2 -q
"$GRAINS" ct-score "$OUT/truth.json" "$OUT/specimen.json" > "$OUT/score.json"
# One line per score (its median and max, IoU its min): the whole table is in score.json.
echo "recovered against the truth (grains ct-score; all of it in $OUT/score.json):"
awk '/^ "[a-z_]+": \{/ {k = $1} /"(median|max|min)"/ {v[k $1] = $2}
     END {for (x in v) printf "%s %.3g\n", x, v[x]}' "$OUT/score.json" | tr -d '",' | sort | sed 's/^/  /'
# VTK frames at the stage starts and ends only (vtk_every beyond the run's steps): the
# pictures need the first and the last.
sed -e 's/^vtk_every = 0$/vtk_every = 100000000/' -e "s|@LIBRARY@|$(realpath "$OUT/specimen.json")|" \
  "$DATA/scenes/twin_demo.toml.in" > "$OUT/twin.toml"
"$GRAINS" run "$OUT/twin.toml" -o "$OUT/run" --no-progress --threads 2
grep "'relax' ends" "$OUT/run/log.txt" | sed 's/^/  /'
"$GRAINS" plot "$OUT/run" -o "$OUT/plots" >/dev/null && echo "plots in $OUT/plots"
"$GRAINS" render "$OUT/run" -o "$OUT/twin_start.png" --frame 0 --color-by velocity
"$GRAINS" render "$OUT/run" -o "$OUT/twin_sheared.png" --color-by velocity
echo "CT specimen: $OUT/specimen.nrrd (labels), fitted library $OUT/specimen.json"
echo "twin run -> $OUT/run (triaxial.csv, series.csv, log.txt); plots -> $OUT/plots"
echo "twin pictures: $OUT/twin_start.png (the scanned grains at their poses), $OUT/twin_sheared.png (after the shear)"
