#!/usr/bin/env bash
# The demo: the whole chain that exists, stage by stage. Each stage is a script
# data/demo/NN-name.sh, run in order with the grains binary and an output folder; each
# prints where its outputs went. A failing stage stops the demo with its exit code.
set -euo pipefail
GRAINS=$(realpath "${1:-build/bin/grains}")
OUT=$(realpath -m "${2:-build/demo}")
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$OUT"
echo "grains demo: $($GRAINS --version)"
echo "outputs under $OUT"
for stage in "$HERE"/[0-9][0-9]-*.sh; do
  name=$(basename "$stage" .sh)
  echo
  echo "== stage $name"
  mkdir -p "$OUT/$name"
  # Prefix assignments are expanded left to right, so DEMO_ROOT must not follow OUT=...
  stage_out="$OUT/$name"
  GRAINS="$GRAINS" DEMO_ROOT="$OUT" OUT="$stage_out" DATA="$HERE/.." bash "$stage"
done
echo
echo "demo finished: every output is under $OUT"
