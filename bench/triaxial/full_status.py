#!/usr/bin/env python3
"""Where the full triaxial runs stand (bench/triaxial/full_run.sh), one line per group:
   python3 bench/triaxial/full_status.py [RUN_KEEP_DIR ...]
   (default: every group in bench/results/triaxial/full/resumable/)
Per group: the stage the run is in and its step; in the shear, the axial strain, q/p (contact
and walls), eps_v, coordination number and the highest q/p so far; the CPU time the parts
recorded (cpu.log), the last part's CPU time per step (its cpu.log line over the steps its
log.txt part ran), and from that the CPU hours left to 40 % axial strain at the strain per
step of the last two rows. A part whose CPU time was not recorded (see parts.log) is missing
from the total; the last cpu.log line is taken as the last part's only when its elapsed time
matches that part's start and end in parts.log (else the rate is reported as not known)."""
import datetime, glob, os, re, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triaxial_rows import peak, read_rows

TARGET = 0.40
dirs = sys.argv[1:] or sorted(d for d in glob.glob(os.path.join(os.path.dirname(__file__), "../results/triaxial/full/resumable/*"))
                              if os.path.exists(os.path.join(d, "log.txt")))
if not dirs:
    sys.exit("full_status.py: no kept runs (no */log.txt) in bench/results/triaxial/full/resumable/")
for d in dirs:
    g = os.path.basename(os.path.normpath(d))
    if not os.path.isfile(os.path.join(d, "log.txt")):
        sys.exit(f"full_status.py: {os.path.join(d, 'log.txt')}: no such file (not a run directory)")
    log = open(os.path.join(d, "log.txt")).read().splitlines()
    # The last part: from its last 'starts at step' / 'resumed at step' to its last 'ends at step'.
    ends = [int(m.group(1)) for m in (re.search(r"ends at step (\d+)", l) for l in log) if m]
    begins = [int(m.group(1)) for m in (re.search(r"(?:starts|resumed) at step (\d+)", l) for l in log) if m]
    stage = next((l for l in reversed(log) if "starts at step" in l), "no stage")
    # cpu.log: one "user system elapsed" line per recorded part (read once).
    cpu, elapsed = [], []
    cpu_log = os.path.join(d, "cpu.log")
    if os.path.exists(cpu_log):
        for l in open(cpu_log):
            if re.match(r"^[0-9.]+ [0-9.]+ [0-9.]+$", l.strip()):
                u, sy, e = map(float, l.split())
                cpu.append(u + sy)
                elapsed.append(e)
    last_steps = 0
    if ends:
        b = [s for s in begins if s < ends[-1]]
        last_steps = ends[-1] - (b[-1] if b else 0)
    per_step = cpu[-1] / last_steps if cpu and last_steps > 0 else float("nan")
    # Pair the last cpu.log line with the last part only if their wall times agree: a part
    # stopped without /usr/bin/time's line would otherwise lend it another part's CPU time.
    parts_log = os.path.join(d, "parts.log")
    if elapsed and os.path.exists(parts_log):
        def stamp(n, l):
            try:
                return datetime.datetime.strptime(" ".join(l.split()[1:7]), "%a %b %d %H:%M:%S %Z %Y")
            except ValueError:
                sys.exit(f"full_status.py: {parts_log}: line {n}: no date after '{l.split()[0]}' ({l.strip()[:60]})")
        plines = [(n, l) for n, l in enumerate(open(parts_log), 1) if l.startswith(("start ", "end "))]
        pair = [(stamp(*a), stamp(*b)) for a, b in zip(plines, plines[1:]) if a[1].startswith("start ") and b[1].startswith("end ")]
        if pair and abs((pair[-1][1] - pair[-1][0]).total_seconds() - elapsed[-1]) > 30:
            per_step = float("nan")  # the last part's CPU time was not recorded
    line = f"{g:16s} {re.sub(r' at step.*', '', stage).strip():28s} step {ends[-1] if ends else 0:>8d}"
    tri = os.path.join(d, "triaxial.csv")
    rows = read_rows(tri)
    if len(rows) >= 2 and "shear" in stage:
        r, r0 = rows[-1], rows[-2]
        eps = r["axial_strain"]
        d_eps = (eps - r0["axial_strain"]) / max(1.0, r["step"] - r0["step"])
        pk = peak(rows)
        left = max(0.0, TARGET - eps) / d_eps if d_eps > 0 else float("nan")
        line += (f"  eps_a {100*eps:6.2f} %  q/p {r['q_over_p']:.3f} (walls {r['q_over_p_wall']:.3f})"
                 f"  eps_v {100*r['volumetric_strain']:+.2f} %  Z {r['coordination_number']:.2f}"
                 f"  peak q/p {pk['q_over_p']:.3f} at {100*pk['axial_strain']:.2f} %"
                 f"  | CPU {sum(cpu)/3600:.2f} h recorded, last part {1e3*per_step:.1f} ms/step"
                 f" -> {left:.3g} steps, {left*per_step/3600:.1f} h to {100*TARGET:.0f} %")
    else:
        line += f"  | CPU {sum(cpu)/3600:.2f} h recorded, last part {1e3*per_step:.1f} ms/step (not shearing yet)"
    print(line)
