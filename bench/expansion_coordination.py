#!/usr/bin/python3
"""What could the seed's sphere packing have counted as its coordination number (7.788)?

Runs the sphere expansion packing (data/scenes/expansion_spheres.toml) to its end and
computes, on the final state, each candidate count per grain: our own (touching contacts,
with and without the walls), without rattlers, each contact counted twice, pairs within a
gap of a fraction of the mean radius, axis-aligned bounding boxes overlapping, bounding
spheres of the boxes overlapping, and the neighbour list's pairs. Spheres only (the gaps
are exact centre distances). Prints one Markdown table; bench/expansion.md shows it.

    PYTHONPATH=build/python /usr/bin/python3 bench/expansion_coordination.py --out /tmp/expansion_spheres
"""
import argparse
import ast
import csv
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

import grains


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=os.path.join(os.path.dirname(__file__), "..", "data", "scenes",
                                                    "expansion_spheres.toml"))
    ap.add_argument("--out", required=True, help="run folder (series.csv gives the final wall positions)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--reuse", action="store_true", help="read OUT/final_state.npz of an earlier run instead of running")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a scene override (a quick look)")
    a = ap.parse_args()
    state = os.path.join(a.out, "final_state.npz")
    if a.reuse and os.path.exists(state):
        st = dict(np.load(state))
    else:
        grains.set_threads(a.threads)
        sets = {"output.vtk_every": 0, "output.checkpoint_every": 0}
        for kv in a.set:
            k, v = kv.split("=", 1)
            sets[k.strip()] = ast.literal_eval(v.strip())  # a Python literal: 500, 0.1, "text"
        s = grains.Scene(a.scene, out=a.out, set=sets)
        s.run()
        c = s.contacts
        touching = np.array(c["touching"]) == 1
        with open(os.path.join(a.out, "series.csv")) as f:
            last = list(csv.DictReader(f))[-1]
        st = dict(x=np.array(s.positions), r=np.array(s.radii), z_all=np.array(s.coordination),
                  ci=np.array(c["i"])[touching], cj=np.array(c["j"])[touching], pairs=len(np.array(c["i"])),
                  lo=np.array([float(last["wall_%s-_position" % ax]) for ax in "xyz"]),
                  hi=np.array([float(last["wall_%s+_position" % ax]) for ax in "xyz"]),
                  void_ratio=s.void_ratio, step=s.step_count, time=s.time)
        np.savez(state, **st)
    x, r, z_all, ci, cj, lo, hi = (st[k] for k in ("x", "r", "z_all", "ci", "cj", "lo", "hi"))
    neighbour_pairs = int(st["pairs"])
    n = len(r)

    # Every pair within the largest reach any candidate needs (sqrt(3) x the radii sum).
    tree = cKDTree(x)
    pairs = tree.query_pairs(2 * np.sqrt(3) * r.max(), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = np.linalg.norm(x[i] - x[j], axis=1)
    gap = d - r[i] - r[j]
    rm = r.mean()

    def per_grain(mask_pairs, wall_counts=None):
        z = np.bincount(i[mask_pairs], minlength=n) + np.bincount(j[mask_pairs], minlength=n)
        if wall_counts is not None:
            z = z + wall_counts
        return z

    wall_gap = np.concatenate([x - r[:, None] - lo, hi - x - r[:, None]], axis=1)  # (n, 6) gaps to the walls

    def walls_within(g):
        return (wall_gap < g).sum(axis=1)

    rows = []
    zc = np.bincount(ci, minlength=n) + np.bincount(cj, minlength=n)
    zw = z_all - zc
    rows.append(("touching grain-grain contacts, 2C/N (our `coordination_number`)", zc.mean()))
    rows.append(("touching contacts incl. walls, per grain (our coordination.csv)", z_all.mean()))
    rattler = z_all <= 1
    rows.append(("the same without rattlers (Z <= 1: %d grains)" % rattler.sum(), z_all[~rattler].mean()))
    nr = z_all < 4
    rows.append(("the same over grains with Z >= 4 only (%d left out)" % nr.sum(), z_all[~nr].mean()))
    rows.append(("each grain-grain contact counted twice, 4C/N", 2 * zc.mean()))
    rows.append(("each contact counted twice, walls included", 2 * zc.mean() + zw.mean()))
    for f in (0.01, 0.02, 0.05, 0.1, 0.2, 0.3):
        g = f * rm
        rows.append(("surface gap < %.2f mean radius, walls included" % f, per_grain(gap < g, walls_within(g)).mean()))
    for f in (0.05, 0.1):
        g = f * np.minimum(r[i], r[j])
        rows.append(("surface gap < %.2f of the smaller radius (grain-grain)" % f, per_grain(gap < g).mean()))
    aabb = np.all(np.abs(x[i] - x[j]) < (r[i] + r[j])[:, None], axis=1)
    rows.append(("axis-aligned bounding boxes overlapping (grain-grain)", per_grain(aabb).mean()))
    rows.append(("axis-aligned bounding boxes overlapping, walls included",
                 per_grain(aabb, walls_within(0.0)).mean()))
    box_sphere = d < np.sqrt(3) * (r[i] + r[j])
    rows.append(("bounding spheres of the boxes (radius sqrt(3) r) overlapping", per_grain(box_sphere).mean()))
    # Means weighted towards the large grains, which touch many small ones (radii 5:1).
    for name, wgt in (("radius", r), ("surface (r^2)", r ** 2), ("volume (r^3)", r ** 3)):
        rows.append(("touching contacts incl. walls, mean weighted by %s" % name, (z_all * wgt).sum() / wgt.sum()))
    big = r >= np.median(r)
    rows.append(("touching contacts incl. walls, the larger half of the grains", z_all[big].mean()))
    inner = np.all((x - lo > 2 * r.max()) & (hi - x > 2 * r.max()), axis=1)
    rows.append(("touching contacts, grains over 2 largest radii from every wall (%d)" % inner.sum(),
                 z_all[inner].mean()))
    rows.append(("neighbour-list pairs (Verlet skin), 2P/N", 2 * neighbour_pairs / n))

    print("final state: %d spheres, void ratio %.4f, step %d, t = %.3f s" % (n, st["void_ratio"], st["step"], st["time"]))
    print()
    print("| what is counted | Z |")
    print("|---|---|")
    for name, z in rows:
        print("| %s | %.3f |" % (name, z))
    print("| the seed's sphere packing (section 6.1) | 7.788 |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
