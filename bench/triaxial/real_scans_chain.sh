#!/usr/bin/env bash
# The whole chain on the real scans: scan -> fit -> library -> sand-sized packing ->
# triaxial -> plot.
#   bash bench/triaxial/real_scans_chain.sh [GRAINS] [OUT] [N_GRAINS] [TARGET_STRAIN]
# 1. `grains fit` every scan in ../shared/data/scans (a scan that cannot be fitted, e.g. an
#    open mesh, is reported and left out; the others make the library);
# 2. `grains library resample` when that command exists (more grains drawn from the fitted
#    shape statistics); otherwise the fitted grains themselves are cycled;
# 3. the triaxial scene (data/scenes/triaxial_demo.toml.in with N grains and the target
#    strain) rescales every grain to 0.60-0.85 mm (Ottawa 20-30), generates, consolidates at
#    100 kPa and shears drained; 4. `grains plot` draws Fig. 25/26 for it.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
GRAINS=$(realpath "${1:-$ROOT/build/bin/grains}")
OUT=$(realpath -m "${2:-$ROOT/bench/results/triaxial/real_scans}")
N=${3:-300}
STRAIN=${4:-0.05}
SCANS=$(realpath "$ROOT/../shared/data/scans")
mkdir -p "$OUT"
t0=$(date +%s)
set +e
"$GRAINS" fit "$SCANS" -o "$OUT/fitted.json" --max-points 3000 -q
rc=$?
set -e
[ -f "$OUT/fitted.json" ] || { echo "grains fit wrote no library (exit $rc)"; exit 1; }
echo "fit: exit $rc (non-zero: some scans were left out), $(grep -o '"id"' "$OUT/fitted.json" | wc -l) grains"
lib="$OUT/fitted.json"
if "$GRAINS" library --help 2>/dev/null | grep -q resample; then
  "$GRAINS" library resample "$lib" -n 100 -o "$OUT/resampled.json" && lib="$OUT/resampled.json"
fi
t1=$(date +%s)
sed -e "s|@LIBRARY@|$lib|" -e "s|^count = 150|count = $N|" -e "s|^target_strain = 0.02|target_strain = $STRAIN|" \
    -e "s|^strain_rate = 0.02|strain_rate = 0.01|" -e "s|^stop = { time = 1.5,|stop = { time = $(echo "$STRAIN * 100 + 1" | bc),|" \
    "$ROOT/data/scenes/triaxial_demo.toml.in" > "$OUT/triaxial_real_scans.toml"
"$GRAINS" run "$OUT/triaxial_real_scans.toml" -o "$OUT/run" --no-progress
t2=$(date +%s)
"$GRAINS" plot "$OUT/run" -o "$OUT/plots"
echo "fit $((t1 - t0)) s, triaxial $((t2 - t1)) s; outputs in $OUT"
