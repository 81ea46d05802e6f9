#!/usr/bin/env bash
# Runs every built benchmark: each executable bench_* found in $1/bin (default build/bin),
# one after another, with its default arguments. A bench that needs arguments or writes
# results is documented in bench/<topic>.md with its exact command; add a line below only
# for benches that need more than their defaults.
set -euo pipefail
BUILD=${1:-build}
shopt -s nullglob
found=0
for b in "$BUILD"/bin/bench_*; do
  [ -x "$b" ] || continue
  found=1
  echo "== $(basename "$b")"
  case "$(basename "$b")" in
    # Needs settled packings: its script settles them (once) and plots.
    bench_support_reuse) bash "$(dirname "$0")/reuse/run.sh" ;;
    *) "$b" ;;
  esac
done
[ "$found" = 1 ] || echo "no bench_* executables in $BUILD/bin (build target 'benchmarks' first)"
# The side-by-side comparison with LIGGGHTS and YADE is slow and installs packages: opt in.
if [ "${COMPARE:-0}" = 1 ]; then
  echo "== bench/compare/run.sh"
  bash "$(dirname "$0")/compare/run.sh" "$BUILD/bench-compare"
fi
