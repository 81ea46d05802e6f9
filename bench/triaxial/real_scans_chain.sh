#!/usr/bin/env bash
# The whole chain on the real scans: scan -> fit -> library -> resampled to sand size ->
# packing -> triaxial -> plot.
#   bash bench/triaxial/real_scans_chain.sh [GRAINS] [OUT] [N_GRAINS] [TARGET_STRAIN]
# 1. `grains fit` every scan in ../shared/data/scans (a scan that cannot be fitted, e.g. the
#    open lidar mesh, is reported and left out; the others make OUT/fitted.json). The scans'
#    traps (large coordinate offsets, PLY doubles, open meshes, mixed m/mm units) are
#    handled by `grains fit` itself; the units do not matter here because step 2 rescales.
# 2. `grains library generate --from OUT/fitted.json --gsd data/gsd/ottawa_20_30.csv`, less the
#    duplicate and partial scans (below):
#    N grains whose shapes are drawn from the fitted ones and whose volume-equivalent
#    diameters follow the Ottawa 20-30 sieve curve by mass (OUT/sand.json).
# 3. the demo's triaxial scene (data/scenes/triaxial_demo.toml.in) on that library, taken
#    as it is (its `diameter` rescaling line dropped: the grains are already sand-sized);
#    N grains, the paper's strain rate 0.01/s and TARGET_STRAIN set with `grains run --set`;
#    generation at 0.45 scale, consolidation at 100 kPa (frictionless), drained shearing
#    with friction 0.3. 4. `grains plot` draws Fig. 25/26 for it (relative paths).
# Times of every step go to OUT/times.txt.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
GRAINS=$(realpath "${1:-$ROOT/build/bin/grains}")
OUT=$(realpath -m "${2:-$ROOT/bench/results/triaxial/real_scans}")
N=${3:-300}
STRAIN=${4:-0.05}
SCANS=$(realpath "$ROOT/../shared/data/scans")
mkdir -p "$OUT"
t0=$(date +%s)
set +e
# (`grains fit DIR` reads one folder; the scans sit in one folder per source)
mapfile -t scan_files < <(find "$SCANS" -type f \( -name '*.ply' -o -name '*.stl' -o -name '*.obj' -o -name '*.off' \) | sort)
"$GRAINS" fit "${scan_files[@]}" -o "$OUT/fitted.json" --max-points 3000 --threads 1 -q > "$OUT/fit.stdout" 2>&1
rc=$?
set -e
cat "$OUT/fit.stdout"
[ -f "$OUT/fitted.json" ] || { echo "grains fit wrote no library (exit $rc)"; exit 1; }
echo "fit: exit $rc (non-zero: some scans were left out), $(grep -o '"id"' "$OUT/fitted.json" | wc -l) grains"
t1=$(date +%s)
# Independent stones only: AAA and E22 are one stone at two resolutions, stone15's closed
# mesh and point cloud one stone (keep the finer / closed one of each; `library generate`
# warns of such pairs), and the open lidar scan is a fit to a partial surface.
"$GRAINS" library generate --from "$OUT/fitted.json" -n "$N" --seed 6 --gsd "$ROOT/data/gsd/ottawa_20_30.csv" \
  --gsd-basis mass --id-prefix sand -o "$OUT/sand.json" \
  --exclude ibois_stone_AAA_lowres_mesh,eesd_stone15_scan_pointcloud_normals,eesd_stoneB_iphone_lidar_OPEN_mesh
t2=$(date +%s)
# The scene as run (the template with the library filled in); the --set values below are
# recorded in OUT/run_command.txt so the run can be repeated exactly.
sed -e "s|@LIBRARY@|sand.json|" -e '/^diameter = /d' "$ROOT/data/scenes/triaxial_demo.toml.in" \
  > "$OUT/triaxial_real_scans.toml"
shear_time=$(echo "$STRAIN * 100 + 1" | bc)
set_args=(--set "particles[0].count=$N" --set "stages[2].effects[0].strain_rate=0.01"
          --set "stages[2].effects[0].target_strain=$STRAIN" --set "stages[2].stop.time=$shear_time")
echo "grains run triaxial_real_scans.toml -o run --threads 1 ${set_args[*]}" > "$OUT/run_command.txt"
OMP_NUM_THREADS=1 "$GRAINS" run "$OUT/triaxial_real_scans.toml" -o "$OUT/run" --threads 1 --no-progress "${set_args[@]}" \
  > "$OUT/run.stdout" 2>&1 || { tail -5 "$OUT/run.stdout"; exit 1; }
t3=$(date +%s)
"$GRAINS" plot "$OUT/run" -o "$OUT/plots" > /dev/null
printf 'fit %d s, resample %d s, triaxial %d s (N = %s grains to %s axial strain, 1 thread)\n' \
  $((t1 - t0)) $((t2 - t1)) $((t3 - t2)) "$N" "$STRAIN" | tee "$OUT/times.txt"
echo "outputs in $OUT"
