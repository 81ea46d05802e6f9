#!/usr/bin/env bash
# Loose and dense specimens of one shape group prepared at chosen void ratios with the
# consolidation key target_void_ratio (docs/triaxial.md "A chosen density"), then sheared
# drained at the paper's 0.01/s to STRAIN: do they reach the same critical void ratio?
# The group's shipped reduced scene (data/scenes/triaxial_<group>_reduced.toml, 500 grains,
# seed 62) with its consolidation stage replaced by overrides; one thread per run, the runs
# side by side.
#   bash bench/triaxial/density.sh GROUP "E1 E2 ..." [OUT]
# Env: STRAIN (0.40), FRICTION (the starting friction, 0.5), SEED (another specimen:
# particles[0].seed; the runs are then e_<E>_seed<SEED>), COUNT (another number of grains in
# the same scene: particles[0].count; the box is sized from the grains, so a larger specimen
# has relatively fewer grains in the loose layer along the walls and reaches denser states;
# give it its own OUT).
# Then: python3 bench/triaxial/summary.py OUT --critical 10, gnuplot bench/triaxial/density.gp
# (bench/triaxial.md "Loose and dense specimens at a chosen void ratio").
set -euo pipefail
main() {
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/target_sets.sh"
ROOT=$(cd "$HERE/../.." && pwd)
GRAINS=${GRAINS:-$ROOT/build/bin/grains}
g=$1
targets=$2
OUT=$(realpath -m "${3:-$ROOT/bench/results/triaxial/density/$g}")
STRAIN=${STRAIN:-0.40}
FRICTION=${FRICTION:-0.5}
mkdir -p "$OUT"
# The table summary.py --critical reads (bench/triaxial/critical_state.sh's columns).
[ -f "$OUT/times.csv" ] || echo "group,particles,seconds,cpu_seconds,steps,log,status" > "$OUT/times.csv"
time=$(awk -v s="$STRAIN" 'BEGIN{print s / 0.01 * 1.02}')
for t in $targets; do
  (
    local e=$t${SEED:+_seed$SEED}
    target_sets "$t" "$FRICTION"
    cmd=("$GRAINS" run "$ROOT/data/scenes/triaxial_${g}_reduced.toml" -o "$OUT/e_$e" --threads 1 --no-progress
      ${SEED:+--set "particles[0].seed=$SEED"} ${COUNT:+--set "particles[0].count=$COUNT"}
      "${target_sets_args[@]}"
      --set "stages[2].effects[0].target_strain=$STRAIN" --set "stages[2].stop.time=$time"
      --set "stages[2].effects[1].every=1000" --set "output.csv_every=2000" --set "output.checkpoint_every=0")
    echo "${cmd[*]}" > "$OUT/e_$e.command"
    local t0=$SECONDS status=complete
    /usr/bin/time -f "%U %S" -o "$OUT/e_$e.cpu" "${cmd[@]}" > "$OUT/e_$e.stdout" 2>&1 || status="exit $?"
    echo "e_$e,$(grep -o '[0-9]* particles' "$OUT/e_$e.stdout" | head -1 | cut -d' ' -f1),$((SECONDS - t0)),$(awk '{print $1 + $2}' "$OUT/e_$e.cpu"),$(grep -o '^grains run: [0-9]*' "$OUT/e_$e.stdout" | cut -d' ' -f3),e_$e/log.txt,$status" >> "$OUT/times.csv"
  ) &
done
wait
}
main "$@"
