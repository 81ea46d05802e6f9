#!/usr/bin/env bash
# Morphology descriptors of the real scans beside the checkout (../shared/data/scans): one
# stone at two resolutions, a stone 400 m from the origin, a flat slab, a point cloud and an
# open partial scan (whose volume-based descriptors come out undefined, with the reason).
set -euo pipefail
SCANS="$DATA/../../shared/data/scans"
if [ ! -d "$SCANS" ]; then
  echo "no real scans at $SCANS: stage skipped"
  exit 0
fi
"$GRAINS" describe "$SCANS"/*/ -o "$OUT/descriptors.txt"
"$GRAINS" describe "$SCANS"/*/ --json -o "$OUT/descriptors.json"
grep -E "^\S|Wadell|min-volume box" "$OUT/descriptors.txt" | head -40
echo "descriptors: $OUT/descriptors.txt (table), $OUT/descriptors.json (JSON)"
