#!/usr/bin/env python3
"""The paper's section 6.2 findings against a set of four triaxial runs, as Markdown.
   python3 bench/triaxial/findings.py SPHERES ELLIPSOIDS SUPERELLIPSOIDS POLY [--window PERCENT]
Each argument is a run folder holding triaxial.csv (the four groups of Table 2 in this
order), or "-" for a group without a specimen (its findings say so). Runs still going are read to the strain they reached: a finding that needs the
critical state (the last WINDOW, default 5 %, of 40 % axial strain) says "not yet" until
every run it compares has reached 40 %; the others are judged on the strain the runs share.
Every verdict is computed from the rows: a difference counts only when it exceeds the
runs' own fluctuation over the window (the larger standard deviation of the two). "Slightly
lower" is read as lower by at most 10 %; a peak counts once q/p has fallen 2 % below it
(a run before its peak can judge a finding only where its q/p so far already decides it)."""
import bisect, os, statistics, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triaxial_rows import peak, read_rows

GROUPS = ["spheres", "ellipsoids", "superellipsoids", "poly"]
END = 0.40

args = sys.argv[1:]
window = 0.05
if "--window" in args:
    i = args.index("--window")
    try:
        window = float(args[i + 1]) / 100
    except (IndexError, ValueError):
        sys.exit(f"findings.py: --window wants a percentage of axial strain, not '{' '.join(args[i + 1:i + 2])}'")
    if not 0 < window <= END:
        sys.exit(f"findings.py: --window {100*window:g}: must lie in (0, {100*END:g}] %")
    del args[i:i + 2]
if len(args) != 4:
    sys.exit(__doc__)
runs = {}
for g, d in zip(GROUPS, args):
    if d == "-":
        continue
    rows = read_rows(os.path.join(d, "triaxial.csv"))
    if not rows:
        sys.exit(f"findings.py: {os.path.join(d, 'triaxial.csv')}: missing or empty ({g})")
    runs[g] = rows


def at(rows, eps):
    """The first row at or beyond axial strain eps (the last row if the run stops short)."""
    e = [r["axial_strain"] for r in rows]
    return rows[min(bisect.bisect_left(e, eps - 1e-9), len(rows) - 1)]


def end_of(g):
    return runs[g][-1]["axial_strain"]


def done(g):
    return end_of(g) >= END - 1e-4


def win(g, key):
    """Mean and standard deviation of a column over the critical-state window."""
    v = [r[key] for r in runs[g] if r["axial_strain"] >= END - window]
    return statistics.mean(v), statistics.pstdev(v)


def order(values):
    return " > ".join(f"{g} {v:.3f}" for g, v in sorted(values.items(), key=lambda kv: -kv[1]))


lo, hi = 100 * (END - window), 100 * END
print("| group | e0 | Z0 | reached eps_a | peak q/p at eps_a | q/p now | eps_v now |")
print("|---|---|---|---|---|---|---|")
HAVE = [g for g in GROUPS if g in runs]
if not HAVE:
    sys.exit("findings.py: no run given")
for g in HAVE:
    r0, pk, last = runs[g][0], peak(runs[g]), runs[g][-1]
    print(f"| {g} | {r0['void_ratio']:.4f} | {r0['coordination_number']:.2f} | {100*last['axial_strain']:.2f} % |"
          f" {pk['q_over_p']:.3f} at {100*pk['axial_strain']:.1f} % | {last['q_over_p']:.3f} | {100*last['volumetric_strain']:+.2f} % |")

shared = min(end_of(g) for g in HAVE)
rows = []


def missing(name, groups):
    """Adds the finding as unjudged when a group it compares has no specimen; True then."""
    absent = [g for g in groups if g not in runs]
    if absent:
        rows.append((name, "", "no specimen of " + ", ".join(absent)))
    return bool(absent)


# 1. Superellipsoids strongest at peak; poly's peak slightly below theirs. A peak counts as
# one only once the run has softened from it (q/p now below it by more than 2 %).
peaks = {g: peak(runs[g])["q_over_p"] for g in HAVE}
passed = {g: runs[g][-1]["q_over_p"] < 0.98 * peaks[g] for g in HAVE}
# A run that has not passed its peak can still rise: the superellipsoids are strongest once
# every other group passed a peak below their highest q/p so far, and are not once a group's
# q/p so far exceeds a peak they have passed.
top = max(peaks, key=peaks.get)
others = [g for g in HAVE if g != "superellipsoids"]
if "superellipsoids" not in runs:
    verdict = "no specimen of superellipsoids"
elif top == "superellipsoids" and all(passed[g] for g in others):
    verdict = "holds"
elif top != "superellipsoids" and passed["superellipsoids"]:
    verdict = f"does not hold ({top} strongest)"
else:
    verdict = "not yet: no peak passed in " + ", ".join(g for g in HAVE if not passed[g])
if len(HAVE) < len(GROUPS) and verdict.startswith(("holds", "does")):
    verdict += " among " + ", ".join(HAVE)
rows.append(("Superellipsoids strongest at peak", f"peak q/p: {order(peaks)}", verdict))
if missing("Poly's peak slightly lower than the superellipsoids'", ["poly", "superellipsoids"]):
    pass
elif passed["poly"] and passed["superellipsoids"]:
    d = peaks["superellipsoids"] - peaks["poly"]
    verdict = ("holds" if 0 < d <= 0.1 * peaks["superellipsoids"] else
               "does not hold (poly above)" if d <= 0 else "poly lower, by more than 10 %")
    rows.append(("Poly's peak slightly lower than the superellipsoids'",
                 f"{peaks['poly']:.3f} against {peaks['superellipsoids']:.3f}", verdict))
else:
    rows.append(("Poly's peak slightly lower than the superellipsoids'",
                 f"{peaks['poly']:.3f} against {peaks['superellipsoids']:.3f}", "not yet"))

# 2. Every specimen softens with dilation: q/p falls from its peak while the volume grows.
soft = []
for g in HAVE:
    pk, last = peak(runs[g]), runs[g][-1]
    drop = 1 - last["q_over_p"] / pk["q_over_p"]
    soft.append((g, drop, last["volumetric_strain"], drop > 0.05 and last["volumetric_strain"] < 0))
rows.append(("Every specimen softens with dilation",
             "; ".join(f"{g}: q/p {100*d:.0f} % below peak, eps_v {100*v:+.1f} %" for g, d, v, _ in soft),
             "holds" if all(s for *_, s in soft) else
             ("does not hold for " if all(done(g) for g in HAVE) else "not (yet) for ")
             + ", ".join(g for g, *_, s in soft if not s)))

# 3. Ellipsoids dilate less than spheres (compared at the strain both runs reached, once that
# is past the peaks' range: 10 %).
if not missing("Ellipsoids dilate less than spheres", ["spheres", "ellipsoids"]):
    both = min(end_of("spheres"), end_of("ellipsoids"))
    vs, ve = at(runs["spheres"], both)["volumetric_strain"], at(runs["ellipsoids"], both)["volumetric_strain"]
    rows.append((f"Ellipsoids dilate less than spheres (at {100*both:.1f} %)",
                 f"eps_v: ellipsoids {100*ve:+.2f} %, spheres {100*vs:+.2f} %",
                 ("holds" if ve > vs else "does not hold") if both >= 0.10 else "not yet (compared from 10 %)"))

# 4-6. The critical state (the window's means), only once the runs compared reached 40 %.
def critical(name, key, groups, judge, need):
    """A critical-state finding over the groups given that have a specimen; the groups in
    need must all have one."""
    if missing(name, need):
        return
    groups = [g for g in groups if g in runs]
    if not all(done(g) for g in groups):
        left = ", ".join(f"{g} at {100*end_of(g):.1f} %" for g in groups if not done(g))
        rows.append((name, "", f"not yet ({left})"))
        return
    m = {g: win(g, key) for g in groups}
    rows.append((name, ", ".join(f"{g} {v:.3f} ± {s:.3f}" for g, (v, s) in m.items()), judge(m)))


def highest(g):
    def judge(m):
        others = [k for k in m if k != g]
        second = max(others, key=lambda k: m[k][0])
        margin, noise = m[g][0] - m[second][0], max(m[g][1], m[second][1])
        size = " (above the fluctuation)" if abs(margin) > noise else f" (within the fluctuation ± {noise:.3f})"
        if margin <= 0:
            return f"does not hold: {second} higher by {-margin:.3f}" + size
        return f"holds, by {margin:.3f}" + size
    return judge


critical(f"Poly highest q/p at the critical state ({lo:.0f}-{hi:.0f} %)", "q_over_p", GROUPS, highest("poly"),
         ["poly", "superellipsoids"])
critical(f"Poly's critical Z much larger than the superellipsoids' ({lo:.0f}-{hi:.0f} %)", "coordination_number",
         ["superellipsoids", "poly"], highest("poly"), ["superellipsoids", "poly"])


def spread(m):
    v = [x for x, _ in m.values()]
    return f"spread {100*(max(v) - min(v)) / statistics.mean(v):.1f} % of the mean"


critical(f"Mean normal force at the critical state varies little with shape ({lo:.0f}-{hi:.0f} %)",
         "mean_normal_force", GROUPS, spread, [])

print(f"\nShared axial strain: {100*shared:.2f} %.\n")
print("| the paper's finding | ours | verdict |")
print("|---|---|---|")
for name, ours, verdict in rows:
    print(f"| {name} | {ours} | {verdict} |")
