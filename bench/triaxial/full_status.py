#!/usr/bin/env python3
"""Where the full triaxial runs stand (bench/triaxial/full_run.sh), one line per group:
   python3 bench/triaxial/full_status.py [--parts] [RUN_KEEP_DIR ...]
   (default: every group in bench/results/triaxial/full/resumable/)
Per group: the stage the run is in and its step; in the shear, the axial strain, q/p (contact
and walls), eps_v, coordination number and the highest q/p so far; the CPU time the parts
recorded (cpu.log), the last part's CPU time per step, and from that the CPU hours left to
40 % axial strain at the strain per step of the last two rows.
--parts: also one line per part (parts.log): its times, exit, steps (log.txt), wall and CPU
time and CPU per step. A part stopped together with its wrappers has no cpu.log line; its CPU
time is then estimated from its steps at the CPU per step of its recorded neighbours, at most
its wall time times its threads (marked "est"), and the run's total is given with and without these estimates.
A cpu.log line belongs to a part only when its elapsed time matches the part's start and end
in parts.log (within 30 s): a part without its line does not lend it another part's time."""
import datetime, glob, math, os, re, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triaxial_rows import peak, read_rows

TARGET = 0.40


def part_table(d, log):
    """The parts of the run kept in d (log: its log.txt lines), in order: dicts with start, end (datetimes; end None
    while running), rc, first and last step (from log.txt: a part begins at its 'resumed at
    step' line and ends at its last 'ends at step'), wall and cpu seconds (cpu None when
    cpu.log has no line for it); and the CPU seconds of all cpu.log lines."""
    parts_log = os.path.join(d, "parts.log")
    parts = []
    if os.path.exists(parts_log):
        for n, l in enumerate(open(parts_log), 1):
            if not l.startswith(("start ", "end ")):
                continue
            try:
                t = datetime.datetime.strptime(" ".join(l.split()[1:7]), "%a %b %d %H:%M:%S %Z %Y")
            except ValueError:
                sys.exit(f"full_status.py: {parts_log}: line {n}: no date after '{l.split()[0]}' ({l.strip()[:60]})")
            if l.startswith("start "):
                m = re.search(r"--threads (\d+)", l)
                parts.append({"start": t, "end": None, "rc": None, "threads": int(m.group(1)) if m else 1})
            elif parts and parts[-1]["end"] is None:
                parts[-1]["end"] = t
                m = re.search(r"rc=(\d+)", l)
                parts[-1]["rc"] = int(m.group(1)) if m else None
            else:
                sys.exit(f"full_status.py: {parts_log}: line {n}: an 'end' without its 'start'")
    # log.txt: one segment per part, split at 'resumed at step'.
    spans = [[0, None]]
    for l in log:
        m = re.search(r"resumed at step (\d+)", l)
        if m:
            spans.append([int(m.group(1)), None])
        m = re.search(r"ends at step (\d+)", l)
        if m:
            spans[-1][1] = int(m.group(1))
    if parts and len(spans) != len(parts):
        sys.exit(f"full_status.py: {parts_log}: {len(parts)} parts, but {os.path.join(d, 'log.txt')} has {len(spans)}")
    if not parts:  # no parts.log: the parts log.txt shows, with no times (no cpu.log line can be matched)
        parts = [{"start": None, "end": None, "rc": None, "threads": 1} for _ in spans]
    cpu = []
    cpu_log = os.path.join(d, "cpu.log")
    if os.path.exists(cpu_log):
        for l in open(cpu_log):
            if re.match(r"^[0-9.]+ [0-9.]+ [0-9.]+$", l.strip()):
                u, sy, e = map(float, l.split())
                cpu.append((u + sy, e))
    k = 0
    for p, (first, last) in zip(parts, spans):
        p["first"], p["last"] = first, last
        p["wall"] = (p["end"] - p["start"]).total_seconds() if p["start"] and p["end"] else None
        p["cpu"] = None
        if k < len(cpu) and p["wall"] is not None and abs(cpu[k][1] - p["wall"]) <= 30:
            p["cpu"] = cpu[k][0]
            k += 1
    return parts, sum(c for c, _ in cpu)


def steps(p):
    return (p["last"] - p["first"]) if p["last"] is not None else 0


def print_parts(g, parts, recorded):
    if parts and parts[0]["start"] is None:
        print(f"  {g:16s} no parts.log: {len(parts)} parts in log.txt, cpu.log's {recorded:.0f} s not matched to them")
        return
    known = [i for i, p in enumerate(parts) if p["cpu"] is not None and steps(p) > 0]
    est_total = 0.0
    for i, p in enumerate(parts):
        if p["cpu"] is not None:
            cpu = f"{p['cpu']:7.0f} s    "
            per = p["cpu"] / steps(p) if steps(p) else float("nan")
        else:
            near = [parts[j] for j in sorted(known, key=lambda j: abs(j - i))[:2]]
            per = sum(q["cpu"] for q in near) / sum(steps(q) for q in near) if near else float("nan")
            est = per * steps(p)
            if p["wall"] is not None:  # no more CPU than its threads had wall time
                est = min(est, p["wall"] * p["threads"])
            per = est / steps(p) if steps(p) else per
            est_total += 0.0 if math.isnan(est) else est
            cpu = f"{est:7.0f} s est"
        when = f"{p['start']:%d %b %H:%M}-{p['end']:%H:%M}" if p["start"] and p["end"] else "(running)"
        wall = f"{p['wall']:6.0f} s" if p["wall"] is not None else "       "
        print(f"  {g:16s} part {i+1:2d}  {when:18s} rc {str(p['rc']):>4s}  steps {p['first']:>8d}-{str(p['last']):>8s}"
              f"  wall {wall}  CPU {cpu}  {1e3*per:5.1f} ms/step")
    print(f"  {g:16s} CPU recorded {recorded:.0f} s ({recorded/3600:.2f} h) in {sum(p['cpu'] is not None for p in parts)} of"
          f" {len(parts)} parts; with the estimates {(recorded+est_total)/3600:.2f} h")


args = sys.argv[1:]
show_parts = "--parts" in args
args = [a for a in args if a != "--parts"]
dirs = args or sorted(d for d in glob.glob(os.path.join(os.path.dirname(__file__), "../results/triaxial/full/resumable/*"))
                      if os.path.exists(os.path.join(d, "log.txt")))
if not dirs:
    sys.exit("full_status.py: no kept runs (no */log.txt) in bench/results/triaxial/full/resumable/")
for d in dirs:
    g = os.path.basename(os.path.normpath(d))
    if not os.path.isfile(os.path.join(d, "log.txt")):
        sys.exit(f"full_status.py: {os.path.join(d, 'log.txt')}: no such file (not a run directory)")
    log = open(os.path.join(d, "log.txt")).read().splitlines()
    ends = [int(m.group(1)) for m in (re.search(r"ends at step (\d+)", l) for l in log) if m]
    stage = next((l for l in reversed(log) if "starts at step" in l), "no stage")
    parts, recorded = part_table(d, log)
    done = [p for p in parts if p["last"] is not None]
    per_step = float("nan")  # the last ended part's CPU per step, when it was recorded
    if done and done[-1]["cpu"] is not None and steps(done[-1]) > 0:
        per_step = done[-1]["cpu"] / steps(done[-1])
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
                 f"  | CPU {recorded/3600:.2f} h recorded, last part {1e3*per_step:.1f} ms/step"
                 f" -> {left:.3g} steps, {left*per_step/3600:.1f} h to {100*TARGET:.0f} %")
    else:
        line += f"  | CPU {recorded/3600:.2f} h recorded, last part {1e3*per_step:.1f} ms/step (not shearing yet)"
    print(line)
    if show_parts:
        print_parts(g, parts, recorded)
