#!/usr/bin/env bash
# Regenerates the project's own synthetic scans: noisy, partial surface samples of known
# shapes (the truth is in each file's header comment). Usage: data/scans/make.sh [GRAINS]
# The four --random-rotation scans committed here were written before `grains sample` took
# the project's one random rotation (grains/shape/random_rotation.h; until 1d762b8 it drew
# Shoemake's rotation from raw uniforms): this script now poses them differently (the
# shape, point count and noise as before; which points --missing drops follows the pose).
# They are kept as they are, because the fit tests and bench/fit.md were measured on them;
# each file's header still gives the quaternion it was made with.
set -euo pipefail
G=${1:-build/bin/grains}
D=$(cd "$(dirname "$0")" && pwd)
"$G" sample --shape 1.6,1.1,0.9,0.7,0.5,0.4,0.7,1.2 -n 1500 --noise 0.01 --random-rotation --seed 1 \
  --centre 12.5,-3,7 -o "$D/poly_noise1.ply"
"$G" sample --shape 3.26,2.67,1.66,1.59,1.81,1.67,0.85,1.0 -n 1500 --noise 0.03 --random-rotation --seed 2 \
  -o "$D/paper_fig5a_noise3.xyz"
"$G" sample --shape 1.2,1.2,1.0,1.0,0.3,0.3,0.3,0.6 -n 1200 --noise 0.005 --missing 0.4 --random-rotation \
  --seed 3 -o "$D/box_like_partial.ply"
"$G" sample --shape 2.0,2.0,0.25,0.25,0.28,0.28,0.9,1.3 -n 1000 --noise 0.01 --random-rotation --seed 4 \
  -o "$D/needle_1to8.xyz"
"$G" sample --shape 1.0,1.0,1.0,1.0,1.0,1.0,1.0,1.0 -n 800 --noise 0.01 --outliers 0.03 --seed 5 \
  -o "$D/sphere_outliers.xyz"
