#!/usr/bin/python3
"""The cost model of bench/scale.md, fitted to the counted runs, and its predictions.

   /usr/bin/python3 bench/scale_model.py [bench/results/scale]

Reads (all written by bench/scale.sh or copied from its runs' summaries):
  counts_p5000.csv      per rank at 1-16 ranks: grains, ghosts, MPI calls and bytes
  callgrind_p5000.csv   per rank at 1, 2, 4 ranks: instructions of the step loop, inside MPI and not
  timing_2026-12-22.csv step-loop seconds of the 2-core runs
  setup.csv             the replicated setup (scene built on every rank) of measured runs
Writes model_predictions.csv and model.png beside them, prints the tables of the page.

Per step at N ranks (one thread each):
  T(N) = t1 * max_r w_r + halo_max(N) * c_byte + msgs_max(N) * lat + colls * log2(N) * (lat + B_coll * c_byte)
with w_r = (owned_r + beta * ghosts_r) / P the rank's share of the one-rank work (beta fitted to the
callgrind rows: a ghost costs beta of an owned grain), halo bytes and messages per step counted,
colls the allreduce + alltoall calls per step, B_coll their bytes. The serial part of a run is its
setup, replicated on every rank: T_run = S_setup + steps * T(N).
"""
import csv
import math
import sys
from collections import defaultdict

import numpy as np

res = sys.argv[1] if len(sys.argv) > 1 else "bench/results/scale"


def rows(name):
    with open(f"{res}/{name}") as f:
        return list(csv.DictReader(f))


counts = defaultdict(list)
for r in rows("counts_p5000.csv"):
    counts[int(r["ranks"])].append(r)
cg = defaultdict(list)
for r in rows("callgrind_p5000.csv"):
    cg[int(r["ranks"])].append(r)
P = sum(int(r["grains"]) for r in counts[1])

# beta: work_r / work_1 * P = owned_r + beta * ghosts_r (least squares over the ranks of N > 1).
w1 = float(cg[1][0]["work_ir"])
A, b = [], []
FIT = (2, 4)  # beta from these; a callgrind run at more ranks checks it
for n, rs in cg.items():
    if n not in FIT:
        continue
    share = {int(r["rank"]): r for r in counts[n]}
    for r in rs:
        c = share[int(r["rank"])]
        A.append(float(c["ghosts"]))
        b.append(float(r["work_ir"]) / w1 * P - float(c["grains"]))
beta = float(np.dot(A, b) / np.dot(A, A)) if A else 1.0
print(f"fitted: a ghost grain costs beta = {beta:.3f} of an owned grain's step work")
for n, rs in sorted(cg.items()):
    tot = sum(float(r["work_ir"]) for r in rs)
    mx = max(float(r["work_ir"]) for r in rs)
    mpi = max(float(r["mpi_ir"]) / float(r["run_ir"]) for r in rs)
    print(f"  callgrind {n} ranks: work summed over ranks {tot / w1:.3f} x one rank's, most loaded rank "
          f"{mx / w1 * n:.3f} x the mean share, inside MPI at most {100 * mpi:.1f} % of a rank's loop")
    if n > 1:
        share = {int(r["rank"]): r for r in counts[n]}
        model = [(int(share[int(r["rank"])]["grains"]) + beta * int(share[int(r["rank"])]["ghosts"])) / P for r in rs]
        print(f"    the counts with beta: summed {sum(model):.3f}, most loaded {max(model) * n:.3f}"
              + ("" if n in FIT else f" (a check: {n} ranks are not in the fit); instruction efficiency "
                 f"{100 * w1 / (n * max(float(r['run_ir']) for r in rs)):.0f} %"))

# Step-loop time of one rank (free host: the fastest runs), per grain-step.
t_rows = rows("timing_2026-12-22.csv")
one = [float(r["loop_s"]) / int(r["steps"]) for r in t_rows if r["grains"] == "5000" and r["ranks"] == "1" and r["threads"] == "1"]
two = [float(r["loop_s"]) / int(r["steps"]) for r in t_rows if r["grains"] == "5000" and r["ranks"] == "2" and r["threads"] == "1"]
t1 = min(one)
print(f"one rank, 5000 grains: {1e3 * t1:.2f} ms a step (fastest of {len(one)}; median {1e3 * np.median(one):.2f})")

# Counts per step at each N (the runs' totals over their steps: setup's few calls included).
per = {}
for n, rs in sorted(counts.items()):
    steps = int(rs[0]["steps"])
    w = [(int(r["grains"]) + beta * int(r["ghosts"])) / P for r in rs]
    per[n] = dict(
        wmax=max(w), wsum=sum(w),
        ghosts=np.mean([int(r["ghosts"]) for r in rs]),
        ghost_ratio=np.mean([int(r["ghosts"]) / int(r["grains"]) for r in rs]),
        grains_max=max(int(r["grains"]) for r in rs),
        halo=max(int(r["p2p_bytes"]) for r in rs) / steps,
        msgs=max(int(r["p2p_messages"]) for r in rs) / steps,
        colls=(int(rs[0]["allreduce_calls"]) + int(rs[0]["alltoall_calls"])) / steps,
        coll_bytes=int(rs[0]["allreduce_bytes"]) / max(1, int(rs[0]["allreduce_calls"])),
        allreduce_bytes_step=int(rs[0]["allreduce_bytes"]) / steps,
        migrations=sum(int(r["migrations"]) for r in rs),
        bytes_per_ghost=(sum(int(r["p2p_bytes"]) for r in rs) / steps / max(1, sum(int(r["ghosts"]) for r in rs))),
    )

# On-node constants fitted to the 2-rank runs on a free host: what the fastest 2-rank step
# costs beyond its most loaded rank's share of the work, spread over its bytes at an assumed
# 1 us shared-memory latency per message and collective (an upper bound: waiting included).
lat_node = 1e-6
p2 = per[2]
extra = max(0.0, min(two) - t1 * p2["wmax"])
fixed = (p2["msgs"] + p2["colls"]) * lat_node
c_node = max(0.0, extra - fixed) / (p2["halo"] + p2["colls"] * p2["coll_bytes"])
print(f"2 ranks: fastest step {1e3 * min(two):.2f} ms, model work share {1e3 * t1 * p2['wmax']:.2f} ms: "
      f"{1e6 * extra:.0f} us a step of exchanges -> c_byte(node) = {1e9 * c_node:.2f} ns/B at 1 us latency")
lat_net, c_net = 1.5e-6, 8.0 / 100e9  # 100 Gb/s, 1.5 us


def step_time(tg, grains, n, wmax, halo, msgs, colls, coll_bytes, c, lat):
    """Seconds a step at n ranks of `grains` grains, one-rank cost tg per grain-step."""
    work = tg * grains * wmax
    comm = halo * c + msgs * lat + colls * math.log2(max(2, n)) * (lat + coll_bytes * c) if n > 1 else 0.0
    return work, comm


# Halo law: recursive bisection of a specimen of P grains into N boxes cuts about 3 (N^(1/3) - 1)
# of its faces' areas inside it, and every cut holds a layer of ghosts x grain spacings thick on
# each side: ghosts over all ranks / P = 6 x (N^(1/3) - 1) / P^(1/3). x fitted to every counted run.
pts = [(P, n, per[n]["ghosts"] * n / P) for n in per if n > 1]
f = np.array([6 * (n ** (1 / 3) - 1) / p ** (1 / 3) for p, n, _ in pts])
y = np.array([g for _, _, g in pts])
x_h = float(np.dot(f, y) / np.dot(f, f))
print(f"halo law: ghosts / grains = 6 x (N^(1/3) - 1) / P^(1/3), x = {x_h:.2f} grain spacings; "
      + ", ".join(f"{p:.0e} grains at {n} ranks: {g:.3f} counted, {x_h * ff:.3f} by the law" for (p, n, g), ff in zip(pts, f)))


def ghost_ratio(grains, n):
    return 6 * x_h * (n ** (1 / 3) - 1) / grains ** (1 / 3)


tg = t1 / P
print("\nmeasured counts (5000 grains) and the model's step at one rank's speed:")
print("| ranks | grains/rank (max) | ghosts/rank (mean) | ghosts/owned | halo KB/step (max rank) | messages/step (max) "
      "| collectives/step | allreduce KB/step | migrations | work max/mean | modelled efficiency (node) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
out = []
for n, q in sorted(per.items()):
    work, comm = step_time(tg, P, n, q["wmax"], q["halo"], q["msgs"], q["colls"], q["coll_bytes"], c_node, lat_node)
    eff = t1 / (n * (work + comm))
    print(f"| {n} | {q['grains_max']} | {q['ghosts']:.0f} | {q['ghost_ratio']:.2f} | {q['halo'] / 1e3:.1f} | {q['msgs']:.1f} | "
          f"{q['colls']:.2f} | {q['allreduce_bytes_step'] / 1e3:.1f} | {q['migrations']} | {q['wmax'] * n:.2f} | {100 * eff:.0f} % |")
    out.append(("p5000 node", P, n, work, comm, eff))

# Predictions: 1e5 on one 16-core node, 1e6 and 1e7 on a cluster (16 ranks a node, 100 Gb/s, 1.5 us).
# The per-rank imbalance of the modelled work is the 16-rank one measured at 5000 grains scaled
# down as the statistical spread (1/sqrt(grains a rank)), floored at the 5 % rebalance threshold.
imb16 = per[16]["wmax"] * 16 / per[16]["wsum"]
bpg = per[16]["bytes_per_ghost"]
msgs16 = per[16]["msgs"]
halo_peak = per[16]["halo"] / (per[16]["ghosts"] * bpg)  # the most sending rank against the mean
colls, coll_bytes = per[16]["colls"], per[16]["coll_bytes"]
print(f"\n16 ranks at 5000 grains: work imbalance {imb16:.2f}; halo {bpg:.0f} B a ghost a step; {msgs16:.1f} messages a step")
print("\npredictions (per step, one-rank speed of this host):")
print("| case | grains | ranks | grains/rank | ghosts/owned | work ms | exchanges ms | efficiency | replicated setup s |")
print("|---|---|---|---|---|---|---|---|---|")
# The replicated setup (each rank builds the whole scene): seconds a grain of the one-process 1e5 run.
setup_per_grain = next(float(r["setup_s"]) / int(r["grains"]) for r in rows("setup.csv")
                       if r["grains"] == "100000" and r["ranks"] == "1")
for case, grains, n, c, lat in (("one node, 16 cores", 1e5, 16, c_node, lat_node),
                                ("cluster 100 Gb/s", 1e6, 64, c_net, lat_net),
                                ("cluster 100 Gb/s", 1e6, 256, c_net, lat_net),
                                ("cluster 100 Gb/s", 1e7, 256, c_net, lat_net),
                                ("cluster 100 Gb/s", 1e7, 1024, c_net, lat_net)):
    npr = grains / n
    gr = ghost_ratio(grains, n)
    imb = max(1.05, 1 + (imb16 - 1) * math.sqrt((P / 16) / npr))
    wmax = imb * (1 + beta * gr) / n
    halo = gr * npr * bpg * halo_peak
    work, comm = step_time(tg, grains, n, wmax, halo, msgs16, colls, coll_bytes, c, lat)
    eff = 1.0 / (n * (work + comm) / (tg * grains))
    setup = f"{setup_per_grain * grains:.0f}"
    print(f"| {case} | {grains:.0e} | {n} | {npr:.0f} | {gr:.2f} | {1e3 * work:.2f} | {1e3 * comm:.3f} | {100 * eff:.0f} % | {setup} |")
    out.append((case, grains, n, work, comm, eff))

with open(f"{res}/model_predictions.csv", "w") as f:
    f.write("case,grains,ranks,work_s,exchange_s,efficiency\n")
    for case, grains, n, work, comm, eff in out:
        f.write(f"{case},{grains:.0f},{n},{work:.6g},{comm:.6g},{eff:.4f}\n")

# Where the 1e5 case on one node loses: each term of its step.
grains, n = 1e5, 16
npr, gr = grains / n, ghost_ratio(1e5, 16)
imb = max(1.05, 1 + (imb16 - 1) * math.sqrt((P / 16) / npr))
p2p = gr * npr * bpg * halo_peak * c_node + msgs16 * lat_node
coll = colls * math.log2(n) * (lat_node + coll_bytes * c_node)
coll_net = colls * math.log2(n) * (lat_net + coll_bytes * c_net)
print(f"1e5 at 16 ranks, one step: ideal work {1e3 * tg * grains / n:.2f} ms x imbalance {imb:.2f} x ghosts {1 + beta * gr:.3f}; "
      f"point-to-point {1e3 * p2p:.2f} ms, collectives {1e3 * coll:.3f} ms (at 100 Gb/s, 1.5 us: {1e3 * coll_net:.3f} ms)")

# The shipped 1e5 scene's whole run at 16 ranks: 16000 steps at most (2000 + 4000 + 10000) after the setup.
case = out[-5]
t_step = case[3] + case[4]
steps_scene = 16000
t16 = setup_per_grain * 1e5 + steps_scene * t_step
t1_run = setup_per_grain * 1e5 + steps_scene * tg * 1e5
print(f"\nshipped 1e5 scene at most 16000 steps: one rank {t1_run / 60:.0f} min, 16 ranks {t16 / 60:.1f} min "
      f"(setup {setup_per_grain * 1e5:.0f} s on every rank): efficiency with the setup {100 * t1_run / (16 * t16):.0f} %, "
      f"step loop alone {100 * case[5]:.0f} %")

# Figure: ghosts per grain counted against the halo law, and the modelled efficiency.
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
ns = np.array(sorted(n for n in per if n > 1))
ax[0].plot(ns, [per[n]["ghosts"] * n / P for n in ns], "o", label="5000 grains: counted")
nn = np.geomspace(2, 1024, 60)
for grains in (5000, 1e5, 1e6, 1e7):
    ax[0].plot(nn, [ghost_ratio(grains, n) for n in nn], "-", label=f"{grains:.0e} grains: law")
ax[0].set_xscale("log", base=2)
ax[0].set_yscale("log")
ax[0].set_xlabel("ranks")
ax[0].set_ylabel("ghosts over all ranks / grains")
ax[0].legend(fontsize=8)
ax[0].grid(True, which="both", alpha=0.3)
eff_cg = [(n, w1 / (n * max(float(r["run_ir"]) for r in rs))) for n, rs in sorted(cg.items())]
ax[1].plot([n for n, _ in eff_cg], [100 * e for _, e in eff_cg], "s", label="5000 grains: instructions (callgrind)")
ax[1].plot(ns, [100 * e for (_, _, n, _, _, e) in out[:len(per)] if n > 1], "o-", label="5000 grains: model, counts")
for grains, c, lat, lab in ((1e5, c_node, lat_node, "1e5, one node"), (1e6, c_net, lat_net, "1e6, 100 Gb/s"),
                            (1e7, c_net, lat_net, "1e7, 100 Gb/s")):
    e = []
    span = nn[nn <= 16] if c == c_node else nn  # one node: its 16 cores
    for n in span:
        npr = grains / n
        gr = ghost_ratio(grains, n)
        imb = max(1.05, 1 + (imb16 - 1) * math.sqrt((P / 16) / npr))
        work, comm = step_time(tg, grains, n, imb * (1 + beta * gr) / n, gr * npr * bpg * halo_peak, msgs16, colls,
                               coll_bytes, c, lat)
        e.append(100 * tg * grains / (n * (work + comm)))
    ax[1].plot(span, e, "-", label=lab + ": model")
ax[1].axhline(80, color="grey", ls=":")
ax[1].set_xscale("log", base=2)
ax[1].set_xlabel("ranks (one thread each)")
ax[1].set_ylabel("parallel efficiency of the step loop (%)")
ax[1].set_ylim(0, 105)
ax[1].legend(fontsize=8)
ax[1].grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(f"{res}/model.png", dpi=90)
