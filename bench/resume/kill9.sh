#!/usr/bin/env bash
# kill -9 at seeded random moments, --resume, and compare every output file (log.txt apart)
# with an uninterrupted run (bench/dem.md, "Resume after kill -9"). From the repository root:
#   bash bench/resume/kill9.sh [SCENE] [TRIALS]      (GRAINS=path/to/grains to test another build)
set -euo pipefail
main() {
scene=${1:-bench/resume/settle_poly.toml}
trials=${2:-5}
g=${GRAINS:-build/bin/grains}
work=build/resume_kill9
rm -rf "$work"; mkdir -p "$work"
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
t0=$(date +%s.%N)
"$g" run "$scene" -o "$work/ref" --no-progress > "$work/ref.out" 2>&1
secs=$(echo "$(date +%s.%N) - $t0" | bc)
same=0
for i in $(seq 1 "$trials"); do
  d="$work/k$i"
  "$g" run "$scene" -o "$d" --no-progress > /dev/null 2>&1 &
  pid=$!
  sleep "$(/usr/bin/python3 -c "import random; random.seed($i); print(round(random.uniform(0.05, 0.6) * $secs, 2))")"
  kill -9 "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  "$g" run "$scene" -o "$d" --no-progress --resume "$d/checkpoint.bin" > "$d.out" 2>&1
  diffs=$(cd "$work/ref" && find . -type f ! -name log.txt | while read -r f; do cmp -s "$f" "../k$i/$f" || echo "$f"; done | wc -l)
  extra=$(comm -13 <(cd "$work/ref" && find . -type f | sort) <(cd "$d" && find . -type f | sort) | wc -l)
  echo "trial $i: $diffs files differ, $extra extra files"
  [ "$diffs" = 0 ] && [ "$extra" = 0 ] && same=$((same + 1))
done
echo "$same of $trials resumed runs byte-identical in every file"
}
main "$@"
