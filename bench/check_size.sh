#!/usr/bin/env bash
# Results stay small: refuse a tracked file under bench/ over 1 MB (1000000 bytes) or a
# checkpoint / binary dump, and a figure under bench/results/ that cannot be remade (no
# NAME.gp beside NAME.png and not named in bench/results/README.md). Run by `make test`.
#   bash bench/check_size.sh [LIMIT_BYTES]
# Reads git's index (what is tracked or staged), so a large file is caught before it is
# committed; outside a git checkout it reads the files on disk. Exit 0 clean, 1 with each
# offending file and its size on stderr, 2 on bad input.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
limit=${1:-1000000}
[[ "$limit" =~ ^[1-9][0-9]*$ ]] || { echo "check_size.sh: LIMIT_BYTES must be a whole number of bytes, not '$limit'" >&2; exit 2; }
cd "$ROOT"

# path<TAB>size of every file under bench/: the index's blob sizes (a clone owned by another
# user is read too: safe.directory given on the command line).
list() {
  if git -c safe.directory='*' rev-parse --is-inside-work-tree > /dev/null 2>&1; then
    # ls-files -s: "MODE BLOB STAGE<TAB>PATH"; cat-file gets "BLOB STAGE<TAB>PATH" and
    # answers "SIZE STAGE<TAB>PATH".
    git -c safe.directory='*' ls-files -s -z -- bench | tr '\0' '\n' | cut -d' ' -f2- \
      | git -c safe.directory='*' cat-file --batch-check='%(objectsize) %(rest)' \
      | awk -F'\t' '{ split($1, a, " "); printf "%s\t%s\n", $2, a[1] }'
  else
    find bench -type f -printf '%p\t%s\n'
  fi
}

bad=0
declare -A tracked=()
while IFS=$'\t' read -r path size; do
  [ -n "$path" ] || continue
  tracked[$path]=1
  if [ "$size" -gt "$limit" ]; then
    echo "check_size.sh: $path: $size bytes, over the $limit-byte limit for bench/ (thin it, e.g. bench/triaxial/thin_csv.py; see bench/results/README.md)" >&2
    bad=1
  fi
  case "$path" in
    *checkpoint*.bin* | *.bin | *.xz | *.gz | *.zst)
      echo "check_size.sh: $path: $size bytes, a checkpoint or binary dump: keep it out of git (bench/results/README.md)" >&2
      bad=1 ;;
  esac
done < <(list)

# Every kept figure beside the command that remakes it.
for path in "${!tracked[@]}"; do
  case "$path" in bench/results/*.png) ;; *) continue ;; esac
  [ -n "${tracked[${path%.png}.gp]:-}" ] && continue
  grep -qF "${path#bench/results/}" bench/results/README.md 2> /dev/null && continue
  echo "check_size.sh: $path: no ${path%.png}.gp beside it and not in bench/results/README.md's figure table: say how it is remade" >&2
  bad=1
done

[ "$bad" = 0 ] && echo "check_size.sh: bench/ holds no file over $limit bytes, no checkpoint, every figure has its command"
exit "$bad"
