#!/usr/bin/env bash
# Side-by-side throughput of grains, LIGGGHTS 3.8 and YADE on the same scenes, one core
# (bench/compare.md says what the scenes are and what was measured here).
#
#   bench/compare/run.sh [OUT_DIR]          (default build/bench-compare)
#
# Installs the Debian packages liggghts and yade when missing (apt-get, only here: they are
# not build or test dependencies). Environment:
#   STEPS=20000      timed sphere steps          SETTLE=40000  untimed settling steps
#   REPEAT=3         timed repetitions (the best is reported: a shared machine only slows down)
#   CORE=0           the core everything is pinned to (taskset)
#   NO_INSTALL=1     never apt-get; skip a code that is missing
#   SKIP="liggghts yade grains"   codes not to run (any of them; grains-superellipsoids: only that scene)
#   YADE_LS=0        skip YADE's level-set superellipsoids (slow: several minutes)
#   SQ_N=250 SQ_STEPS=1000 SQ_SETTLE=15000   the YADE superellipsoid run
#   GRAINS=build/bin/grains      GRAINS_SQ_STEPS=$STEPS   timed superellipsoid steps
#   GRAINS_SCENE=data/scenes/bench_spheres_1000.toml
#   GRAINS_SQ_SCENE=data/scenes/bench_superellipsoids_1000.toml
#   GRAINS_CMD / GRAINS_SQ_CMD   a shell command to time instead of "$GRAINS run SCENE"; it
#                    gets PACKING (the settled packing as CSV: x,y,z,radius), STEPS and OUT
#                    in its environment. Without it: "$GRAINS run SCENE" (PACKING, STEPS in its env).
# grains' throughput: if its output has "N particle-steps/s" or "particle-steps/s: N",
# that number (the timed stage only); otherwise GRAINS_PARTICLES (1000) x STEPS / wall time
# of the whole command, which then includes its setup and settling and understates it.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/build/bench-compare}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
STEPS="${STEPS:-20000}"
SETTLE="${SETTLE:-40000}"
REPEAT="${REPEAT:-3}"
CORE="${CORE:-0}"
SQ_N="${SQ_N:-250}"
SQ_STEPS="${SQ_STEPS:-1000}"
SQ_SETTLE="${SQ_SETTLE:-15000}"
GRAINS="${GRAINS:-$root/build/bin/grains}"
GRAINS_SCENE="${GRAINS_SCENE:-$root/data/scenes/bench_spheres_1000.toml}"
GRAINS_SQ_SCENE="${GRAINS_SQ_SCENE:-$root/data/scenes/bench_superellipsoids_1000.toml}"
GRAINS_PARTICLES="${GRAINS_PARTICLES:-1000}"
results="$out/results.csv"
echo "code,scene,particles,steps,best_wall_s,wall_rate,cpu_rate,note" > "$results.tmp"

pin=()
command -v taskset > /dev/null && pin=(taskset -c "$CORE")
export OMP_NUM_THREADS=1 OMPI_MCA_hwloc_base_binding_policy=none

note() { echo "run.sh: $*" >&2; }
skip() { case " ${SKIP:-} " in *" $1 "*) return 0 ;; esac; return 1; }

ensure() {  # ensure PROGRAM PACKAGE
  command -v "$1" > /dev/null && return 0
  if [ "${NO_INSTALL:-0}" = 1 ]; then note "$1 missing (NO_INSTALL=1): skipped"; return 1; fi
  local sudo=""
  [ "$(id -u)" = 0 ] || sudo=sudo
  note "installing $2 (apt-get)"
  $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$2" \
    || { note "cannot install $2: skipped"; return 1; }
  command -v "$1" > /dev/null
}

# run_timed CMD...: runs CMD with its output in $log; sets $wall (seconds) and $cpu (user +
# sys CPU seconds of CMD and its children, from the shell's `times`: on a shared machine CPU
# time is less disturbed by other jobs than wall time).
run_timed() {
  local t0 t1 ct
  t0=$(date +%s.%N)
  ct=$( { "$@" > "$log" 2>&1; times; } | tail -1 )
  t1=$(date +%s.%N)
  cpu=$(echo "$ct" | awk '{ s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } print s }')
  wall=$(echo "$t0 $t1" | awk '{ print $2 - $1 }')
}

best() { sort -g | tail -1; }   # largest rate
rate() { awk -v n="$1" -v s="$2" -v t="$3" 'BEGIN { if (t > 0) printf "%.4g", n * s / t; else print "" }'; }

packing="$out/settled_spheres_1000.csv"

# ---------------------------------------------------------------- LIGGGHTS, spheres
if ! skip liggghts && ensure liggghts liggghts; then
  note "LIGGGHTS: settling 1000 spheres ($SETTLE steps)"
  log="$out/liggghts_settle.log"
  "${pin[@]}" liggghts -in "$here/liggghts_spheres.in" -var settle "$SETTLE" -var out "$out" -log none > "$log" 2>&1 \
    || { note "LIGGGHTS settling failed, see $log"; }
  if [ -f "$out/settled_spheres.dump" ]; then
    awk 'BEGIN { print "x,y,z,radius" } /^ITEM: ATOMS/ { a = 1; next } a { printf "%s,%s,%s,%s\n", $3, $4, $5, $6 }' \
      "$out/settled_spheres.dump" > "$packing"
    rates=(); cpurates=(); walls=()
    for r in $(seq "$REPEAT"); do
      log="$out/liggghts_spheres_$r.log"
      run_timed "${pin[@]}" liggghts -in "$here/liggghts_spheres_timed.in" -var steps "$STEPS" -var out "$out" -log none
      loop=$(grep -m1 "^Loop time of" "$log" | awk '{print $4}')
      [ -n "$loop" ] || { note "LIGGGHTS timed run failed, see $log"; break; }
      rates+=("$(rate 1000 "$STEPS" "$loop")"); walls+=("$loop")
      [ -n "$cpu" ] && cpurates+=("$(rate 1000 "$STEPS" "$cpu")")
      note "LIGGGHTS spheres run $r: loop ${loop} s, ${rates[-1]} particle-steps/s"
    done
    if [ "${#rates[@]}" -gt 0 ]; then
      echo "liggghts,spheres,1000,$STEPS,$(printf '%s\n' "${walls[@]}" | sort -g | head -1),$(printf '%s\n' "${rates[@]}" | best),$(printf '%s\n' "${cpurates[@]:-}" | best),hertz history; cpu rate includes start-up" >> "$results.tmp"
    fi
  fi

  # ------------------------------------------------------------ LIGGGHTS, superquadrics
  log="$out/liggghts_superquadrics.log"
  "${pin[@]}" liggghts -in "$here/liggghts_superquadrics.in" -var settle 10 -var steps 10 -log none > "$log" 2>&1
  if grep -q "Invalid atom style\|without support for superquadric" "$log"; then
    note "LIGGGHTS: this build has no superquadric particles ($(grep -m1 ERROR "$log"))"
    echo "liggghts,superquadrics,,,,,,not in this build: $(grep -m1 ERROR "$log" | tr ',' ';')" >> "$results.tmp"
  else
    note "LIGGGHTS: superquadrics supported: timing"
    log="$out/liggghts_superquadrics_timed.log"
    run_timed "${pin[@]}" liggghts -in "$here/liggghts_superquadrics.in" -var settle "$SETTLE" -var steps "$STEPS" -log none
    loop=$(grep "^Loop time of" "$log" | tail -1 | awk '{print $4}')
    [ -n "$loop" ] && echo "liggghts,superquadrics,1000,$STEPS,$loop,$(rate 1000 "$STEPS" "$loop"),,blockiness 4 axes 1:1.5:2" >> "$results.tmp"
  fi
fi

# ---------------------------------------------------------------- YADE
if ! skip yade && ensure yade yade; then
  if [ -f "$packing" ]; then
    rates=(); cpurates=(); walls=()
    for r in $(seq "$REPEAT"); do
      log="$out/yade_spheres_$r.log"
      PACKING="$packing" STEPS="$STEPS" SETTLE=5000 run_timed "${pin[@]}" yade -j1 -n -x "$here/yade_spheres.py"
      line=$(grep -m1 "^RESULT" "$log")
      [ -n "$line" ] || { note "YADE spheres failed, see $log"; break; }
      w=$(echo "$line" | sed 's/.*wall_s=\([^ ]*\).*/\1/'); c=$(echo "$line" | sed 's/.*cpu_s=\([^ ]*\).*/\1/')
      walls+=("$w"); rates+=("$(rate 1000 "$STEPS" "$w")"); cpurates+=("$(rate 1000 "$STEPS" "$c")")
      note "YADE spheres run $r: ${w} s, ${rates[-1]} particle-steps/s (cpu ${cpurates[-1]})"
    done
    [ "${#rates[@]}" -gt 0 ] && echo "yade,spheres,1000,$STEPS,$(printf '%s\n' "${walls[@]}" | sort -g | head -1),$(printf '%s\n' "${rates[@]}" | best),$(printf '%s\n' "${cpurates[@]}" | best),Hertz-Mindlin; from LIGGGHTS's settled packing" >> "$results.tmp"
  else
    note "YADE spheres: no settled packing (LIGGGHTS missing?): skipped"
  fi
  if [ "${YADE_LS:-1}" != 0 ]; then
    note "YADE: $SQ_N level-set superellipsoids ($SQ_SETTLE settling + $SQ_STEPS timed steps; minutes)"
    log="$out/yade_superellipsoids.log"
    N="$SQ_N" STEPS="$SQ_STEPS" SETTLE="$SQ_SETTLE" run_timed "${pin[@]}" yade -j1 -n -x "$here/yade_superellipsoids.py"
    line=$(grep -m1 "^RESULT" "$log")
    if [ -n "$line" ]; then
      w=$(echo "$line" | sed 's/.*wall_s=\([^ ]*\).*/\1/'); c=$(echo "$line" | sed 's/.*cpu_s=\([^ ]*\).*/\1/')
      echo "yade,superellipsoids (LS-DEM),$SQ_N,$SQ_STEPS,$w,$(rate "$SQ_N" "$SQ_STEPS" "$w"),$(rate "$SQ_N" "$SQ_STEPS" "$c"),linear law; exponents 0.5 axes 1:1.5:2" >> "$results.tmp"
    else
      note "YADE superellipsoids failed, see $log"
    fi
  fi
fi

# ---------------------------------------------------------------- grains
# grains_steps_seconds LOG -> "STEPS SECONDS" from "grains run: N steps of P particles in X s"
grains_steps_seconds() { sed -n 's/^grains run: \([0-9]*\) steps of [0-9]* particles in \([0-9.]*\) s.*/\1 \2/p' "$1" | tail -1; }

grains_case() {  # grains_case NAME CMD SCENE_FILE TEMPLATE [STEPS]
  local name="$1" cmd="$2" scene="$3" template="$4" reported
  local STEPS="${5:-$STEPS}"
  log="$out/grains_$name.log"
  if [ -n "$cmd" ]; then
    PACKING="$packing" STEPS="$STEPS" OUT="$out/grains_$name" run_timed "${pin[@]}" bash -c "$cmd"
  elif [ -f "$scene" ] && [ -x "$GRAINS" ]; then
    PACKING="$packing" STEPS="$STEPS" run_timed "${pin[@]}" "$GRAINS" run "$scene" --threads 1 --no-progress -o "$out/grains_$name"
  elif [ -f "$template" ] && [ -x "$GRAINS" ]; then
    # The scene of this folder, settled in grains itself. The run is stopped (SIGTERM: grains
    # writes a checkpoint and exits 3) as soon as the "timed" stage starts; each repetition
    # then resumes that checkpoint, and grains reports the steps and seconds of the resumed
    # part only: the timed stage on the settled packing, bit-identical every time.
    local dir="$out/grains_$name" scene_file="$out/grains_$name.toml" pid i line best_r="" best_c=""
    sed -e "s/@SETTLE@/$SETTLE/" -e "s/@STEPS@/$STEPS/" "$template" > "$scene_file"
    rm -rf "$dir"; mkdir -p "$dir"
    note "grains $name: settling ($SETTLE steps)"
    "${pin[@]}" "$GRAINS" run "$scene_file" --threads 1 --no-progress -o "$dir" > "$out/grains_${name}_settle.log" 2>&1 &
    pid=$!
    for i in $(seq 36000); do  # up to 2 h
      grep -q "'timed' starts" "$dir/log.txt" 2> /dev/null && break
      kill -0 "$pid" 2> /dev/null || break
      sleep 0.2
    done
    kill -TERM "$pid" 2> /dev/null; wait "$pid"
    if [ ! -f "$dir/checkpoint.bin" ] || ! grep -q "'timed' starts" "$dir/log.txt" 2> /dev/null; then
      note "grains $name: settling failed, see $out/grains_${name}_settle.log"
      echo "grains,$name,,,,,,settling failed" >> "$results.tmp"
      return
    fi
    cp "$dir/checkpoint.bin" "$out/grains_${name}_settled.bin"
    for r in $(seq "$REPEAT"); do
      log="$out/grains_${name}_$r.log"
      run_timed "${pin[@]}" "$GRAINS" run "$scene_file" --threads 1 --no-progress --resume "$out/grains_${name}_settled.bin" -o "$dir"
      line=$(grep -m1 "^grains run: [0-9]* steps of" "$log")
      [ -n "$line" ] || { note "grains $name resume failed, see $log"; break; }
      local n p secs
      n=$(echo "$line" | awk '{print $3}'); p=$(echo "$line" | awk '{print $6}'); secs=$(echo "$line" | awk '{print $9}')
      GRAINS_PARTICLES="$p"
      best_r=$(printf '%s\n' $best_r "$(rate "$p" "$n" "$secs")" | sort -g | tail -1)
      best_c=$(printf '%s\n' $best_c "$(rate "$p" "$n" "$cpu")" | sort -g | tail -1)
      note "grains $name run $r: $n steps of $p particles in $secs s ($(rate "$p" "$n" "$secs") particle-steps/s, cpu $cpu s)"
    done
    [ -n "$best_r" ] && echo "grains,$name,$GRAINS_PARTICLES,$STEPS,,$best_r,$best_c,own settling of the same scene; resumed timed stage; cpu rate includes start-up" >> "$results.tmp"
    return
  else
    note "grains $name: no scene ($scene or $template) or $GRAINS not built, and no GRAINS_CMD: skipped"
    echo "grains,$name,,,,,,not run: no scene or no grains binary" >> "$results.tmp"
    return
  fi
  # "2.5e6 particle-steps/s" or "particle-steps/s: 2.5e6"
  reported=$(grep -oE "[0-9][0-9.eE+-]* *particle-steps/s|particle-steps/s[ :=]+[0-9][0-9.eE+-]*" "$log" | tail -1 |
             grep -oE "[0-9][0-9.]*([eE][+-]?[0-9]+)?" | head -1)
  if [ -n "$reported" ]; then
    echo "grains,$name,$GRAINS_PARTICLES,$STEPS,,$reported,,reported by grains (its whole run unless the command says otherwise)" >> "$results.tmp"
  else
    echo "grains,$name,$GRAINS_PARTICLES,$STEPS,$wall,$(rate "$GRAINS_PARTICLES" "$STEPS" "$wall"),,whole command timed (includes setup)" >> "$results.tmp"
  fi
}
if ! skip grains; then
  grains_case spheres "${GRAINS_CMD:-}" "$GRAINS_SCENE" "$here/grains_spheres.toml.in"
  skip grains-superellipsoids || grains_case superellipsoids "${GRAINS_SQ_CMD:-}" "$GRAINS_SQ_SCENE" "$here/grains_superellipsoids.toml.in" "${GRAINS_SQ_STEPS:-$STEPS}"
fi

mv "$results.tmp" "$results"

# ---------------------------------------------------------------- table
echo
echo "one core (taskset -c $CORE), best of $REPEAT; particle-steps per second"
awk -F, 'NR > 1 {
  key = $2; sub(/ .*/, "", key); if (key == "superquadrics") key = "superellipsoids"
  if ($1 == "grains" && $6 != "") g[key] = $6
  rows[NR] = $0 }
  END {
    printf "%-9s %-28s %9s %7s %12s %12s  %s\n", "code", "scene", "particles", "steps", "wall rate", "cpu rate", "grains / code"
    for (i = 2; i <= NR; i++) {
      split(rows[i], f, ",")
      key = f[2]; sub(/ .*/, "", key); if (key == "superquadrics") key = "superellipsoids"
      ratio = (f[1] != "grains" && f[6] != "" && (key in g)) ? sprintf("%.2f", g[key] / f[6]) : ""
      printf "%-9s %-28s %9s %7s %12s %12s  %s %s\n", f[1], f[2], f[3], f[4], f[6], f[7], ratio, f[8]
    }
  }' "$results"
echo
echo "results: $results"
