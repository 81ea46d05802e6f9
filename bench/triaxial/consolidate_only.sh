#!/usr/bin/env bash
# Generation + consolidation of one shipped triaxial scene, with the shearing stage cut to
# 0.001 s: the consolidated void ratio e0 for N grains, with extra `grains run --set`
# overrides. The consolidation's kinetic-energy criterion is scaled with N (the shipped
# scenes' 2e-9 J per grain). Appends one line to OUT/e0.csv.
#   bash bench/triaxial/consolidate_only.sh SCENE TAG N [--set KEY=VALUE ...]
# e.g. (bench/triaxial.md, "Why the reduced specimens consolidate looser"):
#   for n in 250 500 1000 2000; do bash bench/triaxial/consolidate_only.sh \
#     data/scenes/triaxial_spheres_reduced.toml spheres_$n $n --set stages[1].stop.steps=200000; done
# Env: GRAINS (binary, default build/bin/grains), OUT (default bench/results/triaxial/consolidation).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
GRAINS=$(realpath "${GRAINS:-$ROOT/build/bin/grains}")
OUT=$(realpath -m "${OUT:-$ROOT/bench/results/triaxial/consolidation}")
scene=$(realpath "$1"); tag=$2; n=$3; shift 3
ke=$(awk -v n="$n" 'BEGIN { printf "%.6g", 2e-9 * n }')
run=$OUT/runs/$tag
mkdir -p "$OUT/runs"
rm -rf "$run"
[ -f "$OUT/e0.csv" ] || echo "tag,particles,consolidation_steps,coordination,void_ratio,box_x,cpu_seconds,extra_sets" > "$OUT/e0.csv"
OMP_NUM_THREADS=1 /usr/bin/time -f "%U %S" -o "$run.cpu" nice -n 15 "$GRAINS" run "$scene" -o "$run" --threads 1 --no-progress \
  --set "particles[0].count=$n" --set "stages[1].stop.kinetic_energy_below=$ke" --set "stages[2].stop.time=0.001" "$@" \
  > "$run.stdout" 2>&1
# The consolidation's last series row: step, coordination, void ratio, x+ - x- (columns by name).
c0=$(awk -F, '$3 == 1 { print $2; exit }' "$run/series.csv")
cpu=$(tail -1 "$run.cpu" | awk '{ print $1 + $2 }')
awk -F, -v t="$tag" -v n="$n" -v c0="$c0" -v cpu="$cpu" -v s="$*" \
  'NR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; next }
   $3 == 1 { l = $0 }
   END { split(l, f, ","); printf "%s,%s,%d,%s,%s,%s,%s,%s\n", t, n, f[2] - c0, f[col["coordination"]],
         f[col["void_ratio"]], f[col["wall_x+_position"]] - f[col["wall_x-_position"]], cpu, s }' \
  "$run/series.csv" | tee -a "$OUT/e0.csv"
