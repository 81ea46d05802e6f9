#!/usr/bin/env bash
# The paper's four shape groups (seed section 6.2, Table 2) through generation,
# consolidation at 100 kPa and drained shearing, then their curves side by side with
# `grains plot` (Fig. 25: q/p and eps_v; Fig. 26: mean normal force and coordination).
#   bash bench/triaxial/run_groups.sh [reduced|full] [GRAINS] [OUT]
# reduced (default): data/scenes/triaxial_<group>_reduced.toml, 500 grains to 5 %.
# full: the paper's 5000 grains to 40 % at dt = 1e-5 s -- hours per group (a bench run).
# Each run's wall and CPU time go to OUT/times.csv; bench/triaxial.md has the numbers.
set -euo pipefail
# The body runs inside main(), read whole before it starts: bash reads a script as it goes,
# so an edit during a run (hours) would be read at the old byte offset (full_run.sh, 21 Dec).
main() {
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
VARIANT=${1:-reduced}
GRAINS=$(realpath "${2:-$ROOT/build/bin/grains}")
OUT=$(realpath -m "${3:-$ROOT/bench/results/triaxial/$VARIANT}")
GROUPS_=${GROUPS_:-"spheres ellipsoids superellipsoids poly"}
THREADS=${THREADS:-1}
# SETS: extra `grains run --set` overrides for every group, space-separated, e.g.
# SETS="stages[2].effects[0].target_strain=0.03" to stop at 3 % when time is short.
SETS=${SETS:-}
set_args=()
set -f; for s_ in $SETS; do set_args+=(--set "$s_"); done; set +f
mkdir -p "$OUT"
suffix=""; [ "$VARIANT" = reduced ] && suffix=_reduced
# seconds: wall clock; cpu_seconds: user + system of the run (what the extrapolation
# uses: on a shared machine the wall time mostly measures the other users).
[ -f "$OUT/times.csv" ] || echo "group,particles,seconds,cpu_seconds,steps,log" > "$OUT/times.csv"
runs=()
one() {  # one group: run, time, summary line
  local g=$1
  scene="$ROOT/data/scenes/triaxial_${g}${suffix}.toml"
  local run="$OUT/$g" t0 t1 n steps
  t0=$(date +%s.%N)
  OMP_NUM_THREADS=$THREADS /usr/bin/time -f "%U %S" -o "$run.cpu" \
    "$GRAINS" run "$scene" -o "$run" --threads "$THREADS" --no-progress ${set_args[@]+"${set_args[@]}"} > "$run.stdout" 2>&1 \
    || { echo "$g: grains run failed (see $run.stdout)"; tail -5 "$run.stdout"; exit 1; }
  t1=$(date +%s.%N)
  local cpu
  cpu=$(tail -1 "$run.cpu" | awk '{print $1 + $2}')
  n=$(grep -m1 '^count' "$scene" | tr -dc 0-9)
  case "$SETS" in *"particles[0].count="*) n=$(echo "$SETS" | sed 's/.*particles\[0\]\.count=\([0-9]*\).*/\1/') ;; esac
  steps=$(tail -1 "$run/triaxial.csv" | cut -d, -f2)
  printf '%s,%s,%.1f,%s,%s,%s\n' "$g" "$n" "$(echo "$t1 - $t0" | bc)" "$cpu" "$steps" "$(basename "$run")/log.txt" >> "$OUT/times.csv"
  [ -z "$SETS" ] || echo "$SETS" > "$run.sets"
  echo "$g: $(echo "$t1 - $t0" | bc) s wall, $cpu s CPU"; cat "$run/log.txt"
}
# JOBS groups at a time (one thread each); the wall times are then per run, with JOBS runs
# sharing the machine.
JOBS=${JOBS:-1}
for g in $GROUPS_; do
  one "$g" &
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || exit 1; done
  runs+=("$OUT/$g")
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || exit 1; done
"$GRAINS" plot "${runs[@]}" -o "$OUT/plots"
echo "figures in $OUT/plots, times in $OUT/times.csv"
}
main "$@"
exit
