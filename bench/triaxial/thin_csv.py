#!/usr/bin/env python3
"""Thin a triaxial run's triaxial.csv (one row per 1e-4 axial strain, ~1.15 MB for a run to
40 %) to under 1 MB, keeping what the bench scripts and figures read from it:
   python3 bench/triaxial/thin_csv.py IN_CSV OUT_CSV [WINDOW_PERCENT]
Kept: the header, the first row, every second row (the rows at each 0.1 % of axial strain
stay, and for each of them the row strain_table.py takes as its base 1 % before, so its
tables at such marks are unchanged), every row of the last WINDOW of axial strain (default
10: summary.py --critical 5 and 10 average over 35-40 % and 30-40 %), the last two rows (full_status.py's strain per step), and the rows that hold the
run's largest q/p (contact and walls), |p/p_wall - 1| and inertial number after 0.2 %
(summary.py's peak and shear checks). The full-resolution files are in git history (see
bench/results/README.md). Writes OUT_CSV through a temporary file beside it."""
import bisect, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triaxial_rows import peak, read_rows

if len(sys.argv) not in (3, 4):
    sys.exit(__doc__)
src, dst = sys.argv[1], sys.argv[2]
window = float(sys.argv[3]) / 100 if len(sys.argv) == 4 else 0.10
rows = read_rows(src)
if len(rows) < 3:
    sys.exit(f"thin_csv.py: {src}: missing or fewer than 3 rows")
with open(src) as f:
    lines = f.read().splitlines()
header, body = lines[0], lines[1:]
if len(body) != len(rows):
    sys.exit(f"thin_csv.py: {src}: {len(body)} lines but {len(rows)} rows (quoted newlines?)")

end = rows[-1]["axial_strain"]
keep = {0, len(rows) - 2, len(rows) - 1}
keep.update(range(0, len(rows), 2))
eps = [r["axial_strain"] for r in rows]
for i, e in enumerate(eps):  # strain_table.py's dilatancy base for a mark at each 0.1 %
    if abs(e * 1e3 - round(e * 1e3)) < 1e-6:
        keep.add(bisect.bisect_left(eps, e - 0.01))
keep.update(i for i, r in enumerate(rows) if r["axial_strain"] >= end - window - 1e-12)
late = [i for i, r in enumerate(rows) if r["axial_strain"] > 0.002] or list(range(len(rows)))
for key in (lambda i: rows[i]["q_over_p"], lambda i: rows[i]["q_over_p_wall"],
            lambda i: abs(rows[i]["p"] / rows[i]["p_wall"] - 1), lambda i: rows[i]["inertial_number"]):
    keep.add(max(late, key=key))
keep.add(rows.index(peak(rows)))

tmp = dst + ".tmp"
with open(tmp, "w") as f:
    f.write(header + "\n")
    for i in sorted(keep):
        f.write(body[i] + "\n")
os.replace(tmp, dst)
print(f"{dst}: {len(keep)} of {len(rows)} rows, {os.path.getsize(dst)} bytes")
