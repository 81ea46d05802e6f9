#!/usr/bin/env bash
# The paper's full triaxial runs (data/scenes/triaxial_<G>.toml: 5000 grains to 40 % axial
# strain, 8-30 h of one core each) in parts that fit a working session. The record of each
# group's run is kept in bench/results/triaxial/full/resumable/<G>/ (CSVs, triaxial.csv thinned
# to under 1 MB by thin_csv.py, log, the parts' CPU times); its checkpoint is not committed
# (bench/ takes no binary and no file over 1 MB: bench/check_size.sh) and stays in the run
# directory. The four runs are finished; their last checkpoints and full-resolution CSVs are
# in git history at 463fb18 (FROM=463fb18 below restores them).
#
#   bash bench/triaxial/full_run.sh run  G SECONDS [GRAINS]   start or resume G for SECONDS
#                                     (NUMERICS=scene: resume with the scene's numerical options;
#                                      THREADS=N: N threads instead of 1, e.g. for the last run left;
#                                      FROM=COMMIT: start from the run state committed at COMMIT)
#   bash bench/triaxial/full_run.sh stop G                      stop a running G (checkpoint written)
#   bash bench/triaxial/full_run.sh save G                      copy the run's record back (after it ended)
#   python3 bench/triaxial/full_status.py [--parts]              where the kept runs stand, CPU left
#
# VARIANT=paper_void_ratios (issue 26): the same scenes with the consolidation replaced by the
# target_void_ratio preparation at the paper's void ratio of the group (spheres 0.633,
# ellipsoids 0.583, superellipsoids 0.481, poly 0.502; docs/triaxial.md "A chosen density"),
# kept in bench/results/triaxial/paper_void_ratios/<G>/, run in build/paper_void_ratios/<G>/.
# The numerical options are this build's defaults (carried contacts, carry_steps 8), where the
# runs in full/ kept those they started with (every contact solved every step).
#
# G: poly | ellipsoids | superellipsoids | spheres. GRAINS: default build/bin/grains.
# `run` works in build/full_runs/<G>/ (with FROM, created from the state committed then), one
# thread (THREADS; results are bit-identical for any thread count), nice 19; at SECONDS it
# stops with SIGTERM, on which grains writes its checkpoint.
# A checkpoint is tied to its scene (hash of the file and the overrides below): resuming
# fails with a named error if data/scenes/triaxial_<G>.toml changed since it was written.
set -euo pipefail
# Everything runs inside main(), read whole before it starts: bash reads a script as it goes,
# so editing this file while a part runs (hours) made the waiting shell go on at its old byte
# offset in the new text (on 21 Dec it ran the `save` branch at a part's end).
main() {
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cmd=${1:?run, stop or save}
G=${2:?group}
case "$G" in poly | ellipsoids | superellipsoids | spheres) ;; *) echo "full_run.sh: unknown group '$G'" >&2; exit 2 ;; esac
scene="data/scenes/triaxial_$G.toml"
keep="$ROOT/bench/results/triaxial/full/resumable/$G"
work=${WORK:-$ROOT/build/full_runs/$G}  # WORK: another run directory of the same layout
variant=()  # the overrides of a variant (part of the checkpoint's scene hash: every part passes them)
case "${VARIANT:-}" in
  "") ;;
  paper_void_ratios)
    # The paper's void ratio and a starting friction loose enough for it at 5000 grains
    # (the frictionless 5000-grain consolidations: 0.642 / 0.464 / 0.447; poly 0.615 at 0.2).
    case "$G" in
      spheres) e=0.633 f=0.3 ;; ellipsoids) e=0.583 f=0.3 ;;
      superellipsoids) e=0.481 f=0.2 ;; poly) e=0.502 f=0.2 ;;
    esac
    keep="$ROOT/bench/results/triaxial/paper_void_ratios/$G"
    work=${WORK:-$ROOT/build/paper_void_ratios/$G}
    source "$ROOT/bench/triaxial/target_sets.sh"
    target_sets "$e" "$f"
    variant=("${target_sets_args[@]}") ;;
  *) echo "full_run.sh: unknown VARIANT '$VARIANT' (paper_void_ratios)" >&2; exit 2 ;;
esac
files=(triaxial.csv series.csv coordination.csv log.txt)
# The grains processes writing to $work/run (not /usr/bin/time or timeout, whose command
# lines hold grains' arguments too). Matched by command line, not by name: grains re-executes
# itself through /proc/self/exe (to set its OpenMP environment), so its name is "exe", and a
# binary may be a copy named otherwise.
run_pids() {
  local p
  for p in $(pgrep -f -- "-o $work/run "); do
    case "$(cat "/proc/$p/comm" 2> /dev/null)" in time | timeout | bash) continue ;; esac
    tr '\0' ' ' < "/proc/$p/cmdline" 2> /dev/null | grep -q -- "run .* -o $work/run " && echo "$p"
  done
  return 0
}

case "$cmd" in
  run)
    seconds=${3:?seconds}
    [[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "full_run.sh: SECONDS must be a whole number of seconds, not '$seconds'" >&2; exit 2; }
    grains=$(realpath "${4:-$ROOT/build/bin/grains}")
    [ -x "$grains" ] || { echo "full_run.sh: no grains binary at $grains" >&2; exit 2; }
    threads=${THREADS:-1}
    [[ "$threads" =~ ^[1-9][0-9]*$ ]] || { echo "full_run.sh: THREADS must be a whole number of threads, not '$threads'" >&2; exit 2; }
    mkdir -p "$work/run"
    if [ ! -f "$work/run/checkpoint.bin" ] && [ -n "${FROM:-}" ]; then
      # The state as committed at FROM (the repository kept checkpoints until 463fb18).
      rel=${keep#"$ROOT/"}
      git -C "$ROOT" cat-file -e "$FROM:$rel/checkpoint.bin.xz" 2> /dev/null \
        || { echo "full_run.sh: FROM=$FROM: no $rel/checkpoint.bin.xz at that commit (the last one with it: 463fb18)" >&2; exit 2; }
      for f in "${files[@]}"; do git -C "$ROOT" show "$FROM:$rel/$f" > "$work/run/$f" 2> /dev/null || rm -f "$work/run/$f"; done
      for f in parts.log cpu.log; do git -C "$ROOT" show "$FROM:$rel/$f" > "$work/$f" 2> /dev/null || rm -f "$work/$f"; done
      git -C "$ROOT" show "$FROM:$rel/checkpoint.bin.xz" | xz -dc > "$work/run/checkpoint.bin.tmp"
      mv "$work/run/checkpoint.bin.tmp" "$work/run/checkpoint.bin"
    elif [ ! -f "$work/run/checkpoint.bin" ] && [ -f "$keep/log.txt" ]; then
      echo "full_run.sh: $G has a kept run ($keep) but no checkpoint in $work/run; checkpoints are not committed: FROM=463fb18 resumes the last committed one" >&2; exit 2
    fi
    args=(run "$scene" -o "$work/run" --threads "$threads" --no-progress --set output.checkpoint_every=50000 "${variant[@]}")
    [ -f "$work/run/checkpoint.bin" ] && args+=(--resume "$work/run/checkpoint.bin")
    # NUMERICS=scene: this part takes the scene's numerical options as this build reads them
    # instead of the run's (grains run --numerics; later parts keep what it ran with).
    if [ -n "${NUMERICS:-}" ]; then
      [ -f "$work/run/checkpoint.bin" ] || { echo "full_run.sh: NUMERICS needs a run to resume" >&2; exit 2; }
      args+=(--numerics "$NUMERICS")
    fi
    echo "start $(date -u) ${args[*]}" >> "$work/parts.log"
    echo "binary $grains ($(git -C "$ROOT" rev-parse --short HEAD))" >> "$work/parts.log"
    cd "$ROOT"
    # nice alone does not order processes across login sessions (autogroup): lower ours too.
    echo 19 > /proc/self/autogroup 2> /dev/null || true
    rc=0
    OMP_NUM_THREADS=$threads nice -n 19 /usr/bin/time -f "%U %S %e" -a -o "$work/cpu.log" \
      timeout -s TERM "$seconds" "$grains" "${args[@]}" >> "$work/stdout.log" 2>&1 || rc=$?
    echo "end $(date -u) rc=$rc" >> "$work/parts.log"
    # 0: the run finished; 124 (timeout's) or 3 (grains' own, on a SIGTERM from elsewhere):
    # stopped, with its checkpoint written.
    [ "$rc" = 0 ] || [ "$rc" = 124 ] || [ "$rc" = 3 ] || { echo "full_run.sh: grains exited with $rc (see $work/stdout.log)" >&2; exit 1; }
    ;;
  stop)
    # SIGTERM to this group's grains alone: grains writes its checkpoint and exits 3, and the
    # waiting /usr/bin/time still writes the part's CPU time. A pkill by command line also hits
    # /usr/bin/time and timeout (theirs holds grains' arguments): that part's CPU time is lost
    # (seven parts on 20-21 Dec).
    mapfile -t pids < <(run_pids)
    [ ${#pids[@]} -gt 0 ] || { echo "full_run.sh: no grains running in $work/run" >&2; exit 1; }
    kill -TERM "${pids[@]}"
    while kill -0 "${pids[@]}" 2> /dev/null; do sleep 1; done
    echo "stopped grains ${pids[*]} ($work/run); the part ends in $work/parts.log"
    ;;
  save)
    [ -f "$work/run/checkpoint.bin" ] || { echo "full_run.sh: no checkpoint in $work/run" >&2; exit 1; }
    if [ -n "$(run_pids)" ] || fuser -s "$work/run/series.csv" 2> /dev/null; then
      echo "full_run.sh: the run in $work is still going; stop it first: bash bench/triaxial/full_run.sh stop $G" >&2; exit 1
    fi
    mkdir -p "$keep"
    # triaxial.csv thinned (bench/ refuses files over 1 MB; the full one stays in $work/run).
    for f in "${files[@]}"; do
      [ -f "$work/run/$f" ] || continue
      if [ "$f" = triaxial.csv ]; then /usr/bin/python3 "$ROOT/bench/triaxial/thin_csv.py" "$work/run/$f" "$keep/$f"
      else cp "$work/run/$f" "$keep/$f.tmp" && mv "$keep/$f.tmp" "$keep/$f"; fi
    done
    for f in parts.log cpu.log; do [ -f "$work/$f" ] && cp "$work/$f" "$keep/$f"; done
    echo "the checkpoint stays in $work/run/checkpoint.bin (not committed)"
    ls -l "$keep"
    ;;
  *) echo "full_run.sh: run, stop or save, not '$cmd'" >&2; exit 2 ;;
esac
}
main "$@"
exit
