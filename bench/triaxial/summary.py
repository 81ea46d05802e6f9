#!/usr/bin/env python3
"""Summary table of triaxial runs (bench/triaxial/run_groups.sh output) as Markdown.
   python3 bench/triaxial/summary.py bench/results/triaxial/reduced
   python3 bench/triaxial/summary.py bench/results/triaxial/critical_state --critical [WINDOW_PERCENT]
Per group: void ratio and coordination at the start of shearing, peak q/p and its axial
strain, final q/p and volumetric strain, the servo's worst lateral error and the worst
wall/contact disagreement during shearing (from series.csv and triaxial.csv), the run's wall
time and, labelled as an extrapolation, the time of the paper's full run (5000 grains,
4e6 shear steps) at the measured CPU cost per particle-step (cpu_seconds of times.csv;
the wall time where a times.csv has none). A times.csv row may name its run's folder, relative
to the root, in a `dir` column (default: the group's name), e.g. the full runs kept under
bench/results/triaxial/full/resumable/."""
import csv, os, re, statistics, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triaxial_rows import peak, read_rows, shear_checks

paper_e = {"spheres": 0.633, "ellipsoids": 0.583, "superellipsoids": 0.481, "poly": 0.502}


def run_dir(root, t):
    """The folder of times.csv row t, or None for a group that was not run; a folder the row
    names in its `dir` column must hold a triaxial.csv (a typo would drop a run silently)."""
    d = os.path.join(root, t.get("dir") or t["group"])
    if os.path.exists(os.path.join(d, "triaxial.csv")):
        return d
    if t.get("dir"):
        sys.exit(f"summary.py: {os.path.join(root, 'times.csv')}: group {t['group']}: dir '{t['dir']}' has no triaxial.csv")
    return None


def critical(root, window):
    """--critical: every run of OUT/times.csv (bench/triaxial/critical_state.sh), in its
    order, with the critical-state columns: q/p averaged over the last WINDOW of axial
    strain (mean, standard deviation, min-max; the walls' q/p next to it), the dilatancy
    d eps_v / d eps_a over that window (-> 0 at the critical state), and the state at the
    end (eps_v, e, Z and mean normal force, these two also averaged over the window)."""
    print(f"| run | e0 | Z0 | peak q/p at eps_a | end eps_a | q/p last {100*window:.0f} % (walls) | std | min-max |"
          " d eps_v/d eps_a last window | eps_v end | e end | Z end (window mean) | mean f_n end (window mean), N | I max |"
          " servo max err | max abs(p/p_wall-1) | CPU time | status |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    compact = []  # the four groups' specimens (shipped, other seeds, other consolidation friction)
    for t in csv.DictReader(open(os.path.join(root, "times.csv"))):
        d = run_dir(root, t)
        if d is None:
            continue
        rows = read_rows(os.path.join(d, "triaxial.csv"))
        pk = peak(rows)
        last = rows[-1]
        end = last["axial_strain"]
        win = [r for r in rows if r["axial_strain"] >= end - window]
        qp = [r["q_over_p"] for r in win]
        qpw = statistics.mean(r["q_over_p_wall"] for r in win)
        dil = (last["volumetric_strain"] - win[0]["volumetric_strain"]) / max(end - win[0]["axial_strain"], 1e-12)
        err, agree, imax = shear_checks(d, rows)
        cpu = float(t["cpu_seconds"]) if t.get("cpu_seconds") else float(t["seconds"])
        print(f"| {t['group']} | {rows[0]['void_ratio']:.3f} | {rows[0]['coordination_number']:.2f} |"
              f" {pk['q_over_p']:.3f} at {100*pk['axial_strain']:.1f} % | {100*end:.1f} % |"
              f" {statistics.mean(qp):.3f} ({qpw:.3f}) | {statistics.pstdev(qp):.3f} | {min(qp):.3f}-{max(qp):.3f} |"
              f" {dil:+.3f} | {100*last['volumetric_strain']:.2f} % | {last['void_ratio']:.3f} |"
              f" {last['coordination_number']:.2f} ({statistics.mean(r['coordination_number'] for r in win):.2f}) |"
              f" {last['mean_normal_force']:.4f} ({statistics.mean(r['mean_normal_force'] for r in win):.4f}) | {imax:.1e} |"
              f" {100*err:.2f} % | {100*agree:.2f} % | {cpu:.0f} s | {t.get('status', '')} |")
        g = t["group"].split("_")[0]
        if t["group"] in paper_e or re.fullmatch(r"[a-z]+_(seed[0-9]+|cf[0-9.]+)", t["group"]):
            compact.append(f"| {t['group']} | {rows[0]['void_ratio']:.3f} ({paper_e[g]}) |"
                           f" {rows[0]['coordination_number']:.2f} | {pk['q_over_p']:.2f} at {100*pk['axial_strain']:.1f} % |"
                           f" {statistics.mean(qp):.3f} ± {statistics.pstdev(qp):.3f} | {100*last['volumetric_strain']:.1f} % |"
                           f" {last['void_ratio']:.3f} | {statistics.mean(r['coordination_number'] for r in win):.2f} |"
                           f" {statistics.mean(r['mean_normal_force'] for r in win):.4f} |")
    order = list(paper_e)
    compact.sort(key=lambda line: order.index(line.split(" | ")[0][2:].split("_")[0]))  # stable: by group
    print(f"\n| specimen | e0 (paper) | Z0 | peak q/p at eps_a | q/p last {100*window:.0f} % (± std) | eps_v at end |"
          f" e at end | Z last {100*window:.0f} % | mean f_n last {100*window:.0f} % (N) |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(compact))


root = sys.argv[1]
if len(sys.argv) > 2 and sys.argv[2] == "--critical":
    critical(root, float(sys.argv[3]) / 100 if len(sys.argv) > 3 else 0.10)
    sys.exit(0)
times = {r["group"]: r for r in csv.DictReader(open(os.path.join(root, "times.csv")))}
print("| group | e at shear start (paper) | Z0 | peak q/p at eps_a | final q/p | final eps_v | final Z |"
      " servo max err | max abs(p/p_wall-1) | I max | wall time | CPU time | steps | CPU s per 1e6 particle-steps | full run, extrapolated |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for g in ["spheres", "ellipsoids", "superellipsoids", "poly"]:
    if g not in times:
        continue
    d = run_dir(root, times[g])
    if d is None:
        continue
    rows = read_rows(os.path.join(d, "triaxial.csv"))
    pk = peak(rows)
    last = rows[-1]
    err, agree, imax = shear_checks(d, rows)
    t = times[g]
    n, sec, steps = int(t["particles"]), float(t["seconds"]), int(t["steps"])
    cpu = float(t["cpu_seconds"]) if t.get("cpu_seconds") else sec
    cost = cpu / (n * steps)  # CPU s per particle-step over the whole run (all stages)
    full_h = cost * 5000 * 4e6 / 3600
    print(f"| {g} | {rows[0]['void_ratio']:.3f} ({paper_e[g]}) | {rows[0]['coordination_number']:.2f} |"
          f" {pk['q_over_p']:.3f} at {100*pk['axial_strain']:.2f} % | {last['q_over_p']:.3f} |"
          f" {last['volumetric_strain']:.4f} | {last['coordination_number']:.2f} | {100*err:.2f} % |"
          f" {100*agree:.2f} % | {imax:.1e} | {sec:.0f} s | {cpu:.0f} s | {steps} | {1e6*cost:.2f} | {full_h:.1f} h |")
