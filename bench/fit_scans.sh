#!/usr/bin/env bash
# The default (distance) fit on EVERY scan in ../shared/data/scans with both solvers: true RMS
# and max (% of the scan's r_eq), CPU and wall time (bench/fit.md; compare with
# bench/fit_independent.py's table).
# Usage: SHARED=../shared bench/fit_scans.sh [GRAINS] [OBJECTIVE] > table.md
# (one thread per fit, --max-points 3000 as the tests use; CPU = user + sys of the whole command)
set -uo pipefail
G=${1:-build/bin/grains}
O=${2:-distance}
S=${SHARED:-../shared}/data/scans
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| scan | points | solver | true RMS % r_eq(scan) | max % | e1 e2 | CPU s | wall s | status |"
echo "|---|---|---|---|---|---|---|---|---|"
for s in ceres ipopt; do
  for f in "$S"/*/*; do
    case "$f" in *.ply|*.stl|*.PLY|*.STL) ;; *) continue ;; esac
    /usr/bin/time -f "%U %S %e" -o "$tmp/t" "$G" fit "$f" -o "$tmp/lib.json" -q --threads 1 --max-points 3000 \
      --objective "$O" --solver "$s" > "$tmp/out" 2>&1
    rc=$?
    read -r us ss wall < <(tail -1 "$tmp/t")
    cpu=$(echo "$us + $ss" | bc)
    if [ $rc -eq 0 ]; then
      /usr/bin/python3 - "$tmp/lib.json" "$(basename "$f")" "$s" "$cpu" "$wall" <<'EOF'
import json, sys
f = json.load(open(sys.argv[1]))["particles"][0]
r = f["fit"]
e = f["shape"]["eps"]
print(f"| {sys.argv[2]} | {r['n_points']} | {sys.argv[3]} | {100 * r['rms_relative']:.3f} | {100 * r['max_relative']:.1f} | "
      f"{e[0]:.3f} {e[1]:.3f} | {float(sys.argv[4]):.2f} | {float(sys.argv[5]):.1f} | "
      f"{'converged' if r['converged'] else 'NOT converged'} |")
EOF
    else
      echo "| $(basename "$f") | | $s | | | | $cpu | $wall | failed (exit $rc) |"
    fi
  done
done
