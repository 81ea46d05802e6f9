#!/bin/bash
# runs_agree.sh GRAINS OUT SCENE [--set ...]: `grains run` of SCENE as one process, on 2 and
# 3 MPI ranks and on 2 ranks of 2 threads gives the same run folder, every file byte for
# byte; then a 3-rank run
# stopped by SIGTERM mid-way (it writes its checkpoint and exits) and resumed on 2 ranks
# ends with the same folder again. The MPI environment comes from ctest (grains_mpi_test's
# variables); MPIEXEC is the launcher.
set -u
GRAINS=$1; OUT=$2; SCENE=$3; shift 3
MPIEXEC=${MPIEXEC:-mpirun}
rm -rf "$OUT"; mkdir -p "$OUT"
fail() { echo "FAILED: $*"; exit 1; }
"$GRAINS" run "$SCENE" -o "$OUT/one" --no-progress "$@" > "$OUT/one.txt" 2>&1 || fail "one process: $(tail -3 "$OUT/one.txt")"
compare() {  # compare DIR: every file of one/ in DIR, and no other file
  local n=0
  for f in $(cd "$OUT/one" && find . -type f | sort); do
    cmp -s "$OUT/one/$f" "$1/$f" || fail "$1/$f differs from the one-process run's"
    n=$((n + 1))
  done
  [ "$(cd "$1" && find . -type f | wc -l)" -eq "$n" ] || fail "$1 holds other files than the one-process run"
  echo "$1: $n files identical"
}
for np in 2 3; do
  "$MPIEXEC" -np $np "$GRAINS" run "$SCENE" -o "$OUT/np$np" --no-progress "$@" > "$OUT/np$np.txt" 2>&1 ||
    fail "$np ranks: $(tail -5 "$OUT/np$np.txt")"
  grep -q "rank $((np - 1)):" "$OUT/np$np.txt" || fail "$np ranks: the summary names no rank $((np - 1))"
  compare "$OUT/np$np"
done
# Ranks x threads: 2 ranks of 2 OpenMP threads each.
OMP_NUM_THREADS=2 "$MPIEXEC" -np 2 -x OMP_NUM_THREADS "$GRAINS" run "$SCENE" -o "$OUT/np2x2" --no-progress "$@" \
  > "$OUT/np2x2.txt" 2>&1 || fail "2 ranks x 2 threads: $(tail -5 "$OUT/np2x2.txt")"
grep -q "2 thread(s) x 2 MPI ranks" "$OUT/np2x2.txt" || fail "2 ranks x 2 threads: the summary does not say so"
compare "$OUT/np2x2"
# Interrupted at 3 ranks once a third of the rows are written, resumed at 2.
rows=$(wc -l < "$OUT/one/series.csv")
"$MPIEXEC" -np 3 "$GRAINS" run "$SCENE" -o "$OUT/cut" --no-progress "$@" > "$OUT/cut.txt" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$OUT/cut/series.csv" ] && [ "$(wc -l < "$OUT/cut/series.csv")" -ge $((rows / 3)) ] && break
  sleep 0.1
done
kill -TERM $pid 2> /dev/null
wait $pid
[ -f "$OUT/cut/checkpoint.bin" ] || fail "the interrupted 3-rank run left no checkpoint: $(tail -5 "$OUT/cut.txt")"
"$MPIEXEC" -np 2 "$GRAINS" run "$SCENE" -o "$OUT/cut" --resume "$OUT/cut/checkpoint.bin" --no-progress "$@" \
  > "$OUT/resumed.txt" 2>&1 || fail "resumed at 2 ranks: $(tail -5 "$OUT/resumed.txt")"
grep -q "resumed at step" "$OUT/cut/log.txt" || fail "the 3-rank run was not interrupted before it ended"
# The resumed folder's log says it was resumed; everything else is the one-process run's.
for f in $(cd "$OUT/one" && find . -type f ! -name log.txt | sort); do
  cmp -s "$OUT/one/$f" "$OUT/cut/$f" || fail "cut/$f (3 ranks, resumed at 2) differs from the one-process run's"
done
echo "interrupted at 3 ranks, resumed at 2: identical"
