#!/usr/bin/env bash
# One thread against two on the same settled packings, interleaved (bench/dem.md, "Two
# threads"). Run from the repository root after building grains:
#   bash bench/threads/run.sh [REPEATS] [STEPS]
# Packings (settled once, kept in build/threads/):
#   poly     the 1000 settled poly-superellipsoids of bench/dem.md (bench/reuse/poly_e05.toml
#            plus a "timed" stage of STEPS steps), with the default carried contacts
#            (carry_steps 8: bench/dem.md, "Carrying touching contacts between solves")
#   polyu    the same packing with every contact solved every step (`carry_steps = 1` in its
#            [contact], the default before 21 Dec 2026), settled so
#   spheres  data/scenes/expansion_spheres.toml stopped as its consolidation starts (5000
#            spheres, servo walls), then STEPS consolidation steps
# Each repetition runs every binary of GRAINS (space-separated; default build/bin/grains)
# with 1 thread (taskset -c 1) and with 2 (taskset -c 0,1), resuming the same checkpoint,
# and prints the step-loop rate grains reports; the summary gives medians and the median of
# the per-repetition speed-ups (a shared host moves single runs by +-20 %: read the spread).
# Nothing else of yours should run meanwhile: two threads need both cores.
set -euo pipefail
# The body runs inside main(), read whole before it starts: bash reads a script as it goes,
# so an edit during a run (hours) would be read at the old byte offset (full_run.sh, 21 Dec).
main() {
repeats=${1:-5}
steps=${2:-5000}
read -r -a bins <<< "${GRAINS:-build/bin/grains}"
for b in "${bins[@]}"; do [ -x "$b" ] || { echo "no grains binary at $b (build it first)" >&2; exit 2; }; done
work=build/threads
mkdir -p "$work"

# settle NAME SCENE STAGE_NAME [--set ...]: runs SCENE on one thread until stage STAGE_NAME
# starts, then SIGTERM (grains writes its checkpoint and exits): NAME.bin is that state.
settle() {
  local name=$1 scene=$2 stage=$3 dir="$work/$1"
  shift 3
  [ -f "$work/$name.bin" ] && return
  rm -rf "$dir"
  "${bins[0]}" run "$scene" --threads 1 --no-progress -o "$dir" "$@" > "$work/$name.settle.log" 2>&1 &
  local pid=$!
  until grep -q "'$stage' starts" "$dir/log.txt" 2> /dev/null; do
    kill -0 "$pid" 2> /dev/null || { echo "settling $name failed: $work/$name.settle.log" >&2; exit 1; }
    sleep 0.2
  done
  kill -TERM "$pid"; wait "$pid" || true
  cp "$dir/checkpoint.bin" "$work/$name.bin"
}

poly_scene="$work/poly.toml"
{ cat bench/reuse/poly_e05.toml; printf '\n[[stages]]\nname = "timed"\nstop = { steps = %d }\n' "$steps"; } > "$poly_scene.tmp"
cmp -s "$poly_scene.tmp" "$poly_scene" 2> /dev/null || { mv "$poly_scene.tmp" "$poly_scene"; rm -f "$work/poly.bin"; }
rm -f "$poly_scene.tmp"
settle poly "$poly_scene" timed
polyu_scene="$work/polyu.toml"
sed 's/^model = "hertz"$/model = "hertz"\ncarry_steps = 1/' "$poly_scene" > "$polyu_scene.tmp"
grep -q '^carry_steps = 1$' "$polyu_scene.tmp" || { echo "run.sh: no [contact] model line to add carry_steps to in $poly_scene" >&2; exit 1; }
cmp -s "$polyu_scene.tmp" "$polyu_scene" 2> /dev/null || { mv "$polyu_scene.tmp" "$polyu_scene"; rm -f "$work/polyu.bin"; }
rm -f "$polyu_scene.tmp"
settle polyu "$polyu_scene" timed
sphere_set=(--set "stages[1].stop.steps=$steps")
# The checkpoint carries the scene's hash, --set included: one per STEPS.
settle "spheres_$steps" data/scenes/expansion_spheres.toml consolidate "${sphere_set[@]}"

# rate BIN THREADS SCENE CHECKPOINT [--set ...] -> particle-steps/s of the step loop
rate() {
  local b=$1 t=$2 scene=$3 ck=$4 cores=1
  shift 4
  [ "$t" = 1 ] || cores=0,1
  OMP_NUM_THREADS=$t taskset -c "$cores" "$b" run "$scene" --threads "$t" --no-progress -o "$work/out" --resume "$ck" "$@" \
    2> "$work/rate.err" | sed -n 's/^grains run: .* s (\([0-9.e+]*\) particle-steps\/s.*/\1/p'
  # A packing settled by an older build keeps the options it ran with (checkpoint v9): it
  # would time that build's defaults, not this one's. Settle again (remove build/threads/).
  if grep -q "as the run ran" "$work/rate.err"; then
    echo "run.sh: $ck was settled with other options than $b's defaults: $(head -1 "$work/rate.err"); remove $work and run again" >&2
    exit 1
  fi
}

# Rows go to a temporary file, renamed when every repetition has run (an interrupted bench
# leaves no partial rows.csv).
rows="$work/rows.csv"
tmp_rows="$rows.tmp"
echo "scene,binary,repeat,threads1,threads2,speedup,load" > "$tmp_rows"
for r in $(seq "$repeats"); do
  for b in "${bins[@]}"; do
    for s in poly polyu spheres; do
      if [ "$s" = poly ]; then args=("$poly_scene" "$work/poly.bin");
      elif [ "$s" = polyu ]; then args=("$polyu_scene" "$work/polyu.bin"); else args=(data/scenes/expansion_spheres.toml "$work/spheres_$steps.bin" "${sphere_set[@]}"); fi
      one=$(rate "$b" 1 "${args[@]}")
      two=$(rate "$b" 2 "${args[@]}")
      [ -n "$one" ] && [ -n "$two" ] || { echo "no rate from grains ($b, $s): see $work/out" >&2; exit 1; }
      sp=$(python3 -c "print('%.3f' % ($two / $one))")
      echo "$s,$b,$r,$one,$two,$sp,$(cut -d' ' -f1 /proc/loadavg)" | tee -a "$tmp_rows"
    done
  done
done
mv "$tmp_rows" "$rows"
python3 - "$rows" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("\nscene      binary                          1 thread (median, range)        2 threads (median, range)       speed-up median (range)")
for key in sorted({(r["scene"], r["binary"]) for r in rows}):
    sel = [r for r in rows if (r["scene"], r["binary"]) == key]
    col = lambda c: [float(r[c]) for r in sel]
    f = lambda v: "%.3e (%.2e-%.2e)" % (statistics.median(v), min(v), max(v))
    sp = col("speedup")
    print("%-10s %-30s %-31s %-31s %.2fx (%.2f-%.2f)" % (key[0], key[1][-30:], f(col("threads1")), f(col("threads2")),
                                                         statistics.median(sp), min(sp), max(sp)))
EOF
echo "rows: $rows"
}
main "$@"
exit
