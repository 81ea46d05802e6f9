#!/usr/bin/env bash
# bench/ct.md "1024^3": a sparse 1024^3 uint16 grains-raw volume (36 ellipsoidal grains of
# 24-44 voxels, a 3 x 3 x 4 grid over the whole image, written a slice at a time by numpy),
# then `grains ct` on 2 threads under /usr/bin/time -v: peak memory of the streamed path,
# where the labels alone of a volume held whole would take 4 GiB.
# Usage: bash bench/ct1024.sh [GRAINS] [OUT]
set -euo pipefail
G=${1:-build/bin/grains}
OUT=${2:-/tmp/bench-ct1024}
mkdir -p "$OUT"
/usr/bin/python3 - "$OUT/s1024.raw" <<'PY'
import sys
import numpy as np
n = 1024
rng = np.random.default_rng(3)
grains = []  # (label, centre, A) with x^T A x <= 1 inside
label = 0
for gz in range(4):
    for gy in range(3):
        for gx in range(3):
            label += 1
            c = np.array([(gx + 0.5) * n / 3, (gy + 0.5) * n / 3, (gz + 0.5) * n / 4]) + rng.uniform(-40, 40, 3)
            r = rng.uniform(12, 22, 3)
            q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            grains.append((label, c, q @ np.diag(1 / r**2) @ q.T, r.max()))
with open(sys.argv[1], "wb") as f:
    f.write(b"grains-raw 1\ndims 1024 1024 1024\ntype uint16\nbyte_order little\nspacing 1 1 1\norigin 0 0 0\nend\n")
    for z in range(n):
        s = np.zeros((n, n), np.uint16)
        for l, c, A, R in grains:
            if abs(z - c[2]) > R + 1:
                continue
            x0, x1 = int(c[0] - R - 1), int(c[0] + R + 2)
            y0, y1 = int(c[1] - R - 1), int(c[1] + R + 2)
            yy, xx = np.mgrid[y0:y1, x0:x1]
            d = np.stack([xx - c[0], yy - c[1], np.full(xx.shape, z - c[2])], -1)
            inside = np.einsum("...i,ij,...j->...", d, A, d) <= 1
            s[y0:y1, x0:x1][inside] = l
        f.write(s.astype("<u2").tobytes())
PY
/usr/bin/time -v "$G" ct "$OUT/s1024.raw" -o "$OUT/s1024.fit.json" -q --threads 2 2> "$OUT/ct.time"
grep -E "User time|System time|Elapsed|Maximum resident" "$OUT/ct.time"
/usr/bin/python3 -c "import json,sys; i=json.load(open(sys.argv[1]))['info']; print({k: i[k] for k in ('labels','fitted','failed','peak_slices_held','seconds')})" "$OUT/s1024.fit.json"
