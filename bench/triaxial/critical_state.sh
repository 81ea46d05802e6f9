#!/usr/bin/env bash
# The paper's critical-state question (seed section 6.2, Figs. 25/26) on the reduced
# specimens: the four shape groups' shipped 500-grain scenes (data/scenes/
# triaxial_<group>_reduced.toml: their generation and consolidation unchanged) sheared on
# to STRAIN (default 40 %) axial strain, plus cheap checks on spheres:
#   spheres_dt1e-5   the shear time step of the paper (1e-5 s) instead of the reduced
#                    scenes' 1e-4 s (is the step small enough?)
#   spheres_loose    consolidated with friction 0.3 instead of frictionless (a looser
#                    specimen: does the critical state forget the initial density?)
#   spheres_rate0.05 axial strain rate 0.05/s instead of the paper's 0.01/s (quasi-static?)
# and any GROUP_cfF (consolidation friction F: poly_cf0.02 is denser than the shipped 0.2)
# or GROUP_seedS (another specimen of the group: particles[0].seed = S; the scenes' is 62).
# Every run is one thread under `nice -n 15`, one after another, each under a `timeout`
# that ends it by DEADLINE (the engine writes a checkpoint on SIGTERM and its CSVs hold
# every row up to then; times.csv then says "timeout").
#   bash bench/triaxial/critical_state.sh [GRAINS] [OUT]
# Env: RUNS (the runs, in order; default below), STRAIN (0.40), RATE (0.01, 1/s),
#      DEADLINE (UTC time of day or anything `date -d` reads; default 21:35 UTC today).
# Then: python3 bench/triaxial/summary.py OUT --critical  (the table in bench/triaxial.md)
# and the figures (OUT/plots*, made here by `grains plot`).
set -euo pipefail
# The body runs inside main(), read whole before it starts: bash reads a script as it goes,
# so an edit during a run (hours) would be read at the old byte offset (full_run.sh, 21 Dec).
main() {
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
GRAINS=$(realpath "${1:-$ROOT/build/bin/grains}")
OUT=$(realpath -m "${2:-$ROOT/bench/results/triaxial/critical_state}")
RUNS=${RUNS:-"spheres spheres_loose spheres_rate0.05 poly superellipsoids ellipsoids spheres_dt1e-5 poly_cf0.02 poly_seed63 superellipsoids_seed63 ellipsoids_seed63 spheres_seed63"}
STRAIN=${STRAIN:-0.40}
RATE=${RATE:-0.01}
DEADLINE=$(date -u -d "${DEADLINE:-21:35 UTC}" +%s)
mkdir -p "$OUT"
[ -f "$OUT/times.csv" ] || echo "group,particles,seconds,cpu_seconds,steps,log,status" > "$OUT/times.csv"

one() {  # TAG: run it (scene and overrides from the tag)
  local tag=$1 g=${1%%_*} rate=$RATE dt=1e-4 every=1000
  local sets=()
  case $tag in
    *_dt1e-5)   dt=1e-5; every=10000 ;;
    *_rate*)    rate=${tag##*_rate} ;;
    *_loose)    sets+=(--set "stages[1].materials[0].friction=0.3") ;;
    *_cf*)      sets+=(--set "stages[1].materials[0].friction=${tag##*_cf}") ;;
    *_seed*)    sets+=(--set "particles[0].seed=${tag##*_seed}") ;;
  esac
  # shearing time = strain / rate, plus 2 % for the stop check
  local stime
  stime=$(awk -v s="$STRAIN" -v r="$rate" 'BEGIN { printf "%.6g", 1.02 * s / r }')
  sets+=(--set "stages[2].dt=$dt" --set "stages[2].effects[0].strain_rate=$rate"
         --set "stages[2].effects[0].target_strain=$STRAIN" --set "stages[2].stop.time=$stime"
         --set "stages[2].effects[1].every=$every" --set "output.csv_every=$((every * 2))")
  local scene="$ROOT/data/scenes/triaxial_${g}_reduced.toml" run="$OUT/$tag"
  local left=$((DEADLINE - $(date +%s)))
  if [ "$left" -lt 60 ]; then echo "$tag: not started (deadline)"; return 0; fi
  echo "grains run data/scenes/triaxial_${g}_reduced.toml -o $tag --threads 1 --no-progress ${sets[*]}" > "$run.command"
  rm -rf "$run"
  local t0 t1 rc=0 status=complete
  t0=$(date +%s.%N)
  OMP_NUM_THREADS=1 nice -n 15 /usr/bin/time -f "%U %S" -o "$run.cpu" \
    timeout -s TERM "$left" "$GRAINS" run "$scene" -o "$run" --threads 1 --no-progress "${sets[@]}" \
    > "$run.stdout" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  [ "$rc" -eq 0 ] || status="exit $rc"
  [ "$rc" -eq 124 ] && status=timeout
  local cpu steps n
  cpu=$(grep -E '^[0-9.]+ [0-9.]+$' "$run.cpu" | tail -1 | awk '{print $1 + $2}')
  n=$(grep -m1 '^count' "$scene" | tr -dc 0-9)
  steps=$(tail -1 "$run/triaxial.csv" 2>/dev/null | cut -d, -f2)
  printf '%s,%s,%.1f,%s,%s,%s,%s\n' "$tag" "$n" "$(echo "$t1 - $t0" | bc)" "$cpu" "${steps:-0}" \
    "$tag/log.txt" "$status" >> "$OUT/times.csv"
  echo "$tag: $status, $(echo "$t1 - $t0" | bc) s wall, $cpu s CPU, to eps_a = $(tail -1 "$run/triaxial.csv" | cut -d, -f3)"
}

for tag in $RUNS; do one "$tag"; done
# Figures: the four groups (Fig. 25/26 style), and the spheres' checks.
groups=()
for g in spheres ellipsoids superellipsoids poly; do [ -f "$OUT/$g/triaxial.csv" ] && groups+=("$OUT/$g"); done
[ ${#groups[@]} -eq 0 ] || "$GRAINS" plot "${groups[@]}" -o "$OUT/plots"
checks=()
for t in spheres spheres_dt1e-5 spheres_rate0.05 spheres_loose; do [ -f "$OUT/$t/triaxial.csv" ] && checks+=("$OUT/$t"); done
[ ${#checks[@]} -lt 2 ] || "$GRAINS" plot "${checks[@]}" -o "$OUT/plots_spheres_checks"
# The paper's critical-state comparison (poly against superellipsoids) with the other
# specimens of both groups: another seed, and poly consolidated denser (friction 0.02).
ps=()
for t in poly poly_seed63 poly_cf0.02 superellipsoids superellipsoids_seed63; do [ -f "$OUT/$t/triaxial.csv" ] && ps+=("$OUT/$t"); done
[ ${#ps[@]} -lt 3 ] || "$GRAINS" plot "${ps[@]}" -o "$OUT/plots_poly_super"
echo "outputs in $OUT"
}
main "$@"
exit
