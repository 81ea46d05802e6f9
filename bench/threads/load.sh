#!/usr/bin/env bash
# The drum scene (data/scenes/drum_stl.toml, 300 grains in a turning STL drum) shortened to
# TIME s, on a host busy with other work: 1 thread against 2 threads with each OpenMP wait
# policy (unset: grains run's default; passive; active), interleaved, the order rotated per
# repetition. Prints the step-loop rate grains reports per run, then the medians.
#   bash bench/threads/load.sh [REPEATS] [TIME]      (from the repository root)
set -euo pipefail
main() {
repeats=${1:-3}
time=${2:-0.03}
g=${GRAINS:-build/bin/grains}
work=build/threads_load
mkdir -p "$work"
configs=("1 unset" "2 unset" "2 passive" "2 active")
: > "$work/rates.txt"
for r in $(seq 1 "$repeats"); do
  for c in $(seq 0 3); do
    k=$(( (c + r) % 4 ))
    read -r threads policy <<< "${configs[$k]}"
    env_args=()
    [ "$policy" != unset ] && env_args=("OMP_WAIT_POLICY=$policy")
    out=$(env -u OMP_WAIT_POLICY "${env_args[@]}" "$g" run data/scenes/drum_stl.toml --threads "$threads" --no-progress \
          -o "$work/run" --set "stages[0].stop.time=$time" --set output.vtk_every=0 --set output.checkpoint_every=0 2>&1 \
          | grep 'particle-steps/s')
    rate=$(sed -E 's/.*\(([0-9.e+]+) particle-steps.*/\1/' <<< "$out")
    echo "rep $r threads $threads policy $policy rate $rate load $(cut -d' ' -f1 /proc/loadavg)" | tee -a "$work/rates.txt"
  done
done
for c in "${configs[@]}"; do
  read -r threads policy <<< "$c"
  grep " threads $threads policy $policy " "$work/rates.txt" | awk '{print $8}' | sort -g \
    | awk -v t="$threads" -v p="$policy" '{a[NR]=$1} END {printf "threads %s policy %-7s median %.3e particle-steps/s over %d runs\n", t, p, a[int((NR+1)/2)], NR}'
done
}
main "$@"
