#!/usr/bin/env python3
"""A run's triaxial.csv at chosen axial strains, as Markdown: q/p (contact and walls),
eps_v, the dilatancy rate d(eps_v)/d(eps_a) over the preceding 1 % of axial strain, void
ratio, coordination number, mean normal force. Shows the approach to the critical state
(q/p level, eps_v and e flattening, dilatancy -> 0).
   python3 bench/triaxial/strain_table.py RUN_DIR [STRAIN_PERCENT ...]"""
import bisect, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triaxial_rows import peak, read_rows

run = sys.argv[1]
rows = read_rows(os.path.join(run, "triaxial.csv"))
if not rows:
    sys.exit(f"strain_table.py: {os.path.join(run, 'triaxial.csv')}: missing or empty")
eps = [r["axial_strain"] for r in rows]
end = eps[-1]
marks = [float(x) / 100 for x in sys.argv[2:]] or [0.01, 0.02, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40]
marks = [m for m in marks if m <= end + 1e-9]
if not marks or abs(marks[-1] - end) > 1e-4:
    marks.append(end)
pk = peak(rows)
print(f"start: e0 = {rows[0]['void_ratio']:.4f}, Z0 = {rows[0]['coordination_number']:.3f}; "
      f"peak q/p = {pk['q_over_p']:.3f} (walls {pk['q_over_p_wall']:.3f}) at eps_a = {100*pk['axial_strain']:.2f} %; "
      f"end at eps_a = {100*end:.2f} % (step {int(rows[-1]['step'])})\n")
print("| eps_a | q/p (walls) | eps_v | d eps_v / d eps_a (last 1 %) | e | Z | mean normal force (N) |")
print("|---|---|---|---|---|---|---|")
for m in marks:
    i = min(bisect.bisect_left(eps, m - 1e-9), len(rows) - 1)
    r = rows[i]
    j = max(bisect.bisect_left(eps, r["axial_strain"] - 0.01), 0)
    de = r["axial_strain"] - rows[j]["axial_strain"]
    dil = (r["volumetric_strain"] - rows[j]["volumetric_strain"]) / de if de > 0 else float("nan")
    print(f"| {100*r['axial_strain']:.2f} % | {r['q_over_p']:.3f} ({r['q_over_p_wall']:.3f}) | {100*r['volumetric_strain']:.2f} % |"
          f" {dil:+.3f} | {r['void_ratio']:.4f} | {r['coordination_number']:.3f} | {r['mean_normal_force']:.4f} |")
