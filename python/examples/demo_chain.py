#!/usr/bin/env python3
"""The demo's chain from Python: scans -> fits -> library -> a short packing -> (optionally)
a short triaxial test -> a Matplotlib figure (skipped when Matplotlib is not installed).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/demo_chain.py [-o OUT] [--triaxial]

Inputs are the project's synthetic scans (data/scans), the demo's packing scene template
(data/scenes/packing_demo.toml.in) and, for the triaxial test, the demo's
scene template (data/scenes/triaxial_demo.toml.in). Everything is written under OUT
(default build/demo_chain). The packing takes some tens of seconds on two cores; the
triaxial test (--triaxial) several minutes.
"""
import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

import grains

ROOT = Path(__file__).resolve().parents[2]



def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--out", default=str(ROOT / "build" / "demo_chain"), help="output folder")
    ap.add_argument("--count", type=int, default=80, help="grains in the packing (default 80)")
    ap.add_argument("--triaxial", action="store_true", help="also run the demo's short triaxial test (minutes)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. Scans: what grains reads from each file (points in the file's frame, faces if a mesh).
    scans = sorted(p for p in (ROOT / "data" / "scans").iterdir() if p.suffix in (".ply", ".xyz"))
    for p in scans:
        s = grains.read_scan(p)
        print(f"scan {p.name}: {len(s)} points, {len(s.faces)} faces{', closed' if s.closed else ''}")

    # 2. Fits: all scans at once (the batch of `grains fit`; failures are reported, not fatal).
    t0 = time.perf_counter()
    fitted, failures = grains.fit_files(scans, max_points=3000)
    for f, msg in failures.items():
        print(f"fit failed: {msg}", file=sys.stderr)
    for p in fitted:
        r = p.fit
        print(f"fit {p.id}: e = {p.shape.e1:.3f} {p.shape.e2:.3f}, rms {100 * r['rms_relative']:.2f} % of r_eq")
    print(f"{len(fitted)} grains fitted in {time.perf_counter() - t0:.1f} s")
    fitted.write(out / "fitted.json")
    a = fitted.to_arrays()
    print("equivalent diameters:", np.round(a["equivalent_diameter"], 4))

    # 3. Library: the fitted shapes resampled into a larger library (leaving out the 1:8
    # needle, too long for a small box, and the fit to outliers), and a Table 2 preset.
    lib = grains.generate_library(200, from_=fitted, diameter=0.03, seed=2,
                                  exclude=[i for i in ("needle_1to8", "sphere_outliers") if i in fitted])
    lib.write(out / "resampled.json")
    preset = grains.generate_library(200, preset="table2-poly", gsd=ROOT / "data" / "gsd" / "ottawa_20_30.csv")
    print(f"library: {len(lib)} resampled grains, {len(preset)} Table 2 grains "
          f"(d50 {1e3 * np.median(preset.to_arrays()['equivalent_diameter']):.3f} mm)")

    # 4. A short packing of the resampled grains, watched every 500 steps.
    scene_file = out / "packing.toml"
    # The demo's packing scene (data/scenes/packing_demo.toml.in), with this library's grains.
    text = (ROOT / "data" / "scenes" / "packing_demo.toml.in").read_text()
    shape = f'library = "{(out / "resampled.json").resolve()}"\ndiameter = [0.02, 0.04]'
    scene_file.write_text(text.replace("\n@SHAPE@\n", "\n" + shape + "\n"))
    scene = grains.Scene(scene_file, set={"particles[0].count": args.count, "output.vtk_every": 0,
                                          "output.progress": False}, out=out / "packing")
    heights = []

    def watch(s):
        z = s.positions[:, 2]  # a view: no copy
        heights.append((s.time, float(z.mean()), s.mean_coordination))
        print(f"  t = {s.time:.3f} s: mean height {z.mean():.4f} m, coordination {s.mean_coordination:.2f}")

    t0 = time.perf_counter()
    scene.run(watch, every=500)
    print(f"packing: {scene.step_count} steps in {time.perf_counter() - t0:.1f} s, void ratio "
          f"{scene.void_ratio:.3f} (the box's), bed void ratio {scene.bed_void_ratio:.3f} (below its free surface "
          f"at z = {scene.bed_surface:.3f} m); run folder {scene.out}")
    series = grains.read_series(out / "packing")

    triaxial = None
    if args.triaxial:
        text = (ROOT / "data" / "scenes" / "triaxial_demo.toml.in").read_text()
        tri_file = out / "triaxial_demo.toml"
        tri_file.write_text(text.replace("@LIBRARY@", str((out / "resampled.json").resolve())))
        tri = grains.Scene(tri_file, out=out / "triaxial", progress=True)
        for k, name in enumerate(tri.stage_names):
            tri.run_stage()
            print(f"triaxial stage {k} '{name}' done at t = {tri.time:.4f} s")
        triaxial = grains.read_triaxial(out / "triaxial")

    # 5. The figure (Matplotlib from Debian: python3-matplotlib), else the numbers only.
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed (apt-get install python3-matplotlib): figure skipped")
        print("packing series columns:", ", ".join(list(series)[:8]), "...")
        return
    n = 3 if triaxial is not None else 2
    fig, ax = plt.subplots(1, n, figsize=(4.5 * n, 3.6))
    ax[0].plot(series["time"], series["kinetic_total"])
    ax[0].set(xlabel="t (s)", ylabel="kinetic energy (J)", yscale="log", title="packing")
    h = np.array(heights)
    ax[1].plot(h[:, 0], h[:, 2])
    ax[1].set(xlabel="t (s)", ylabel="mean coordination", title="packing")
    if triaxial is not None:
        ax[2].plot(100 * triaxial["axial_strain"], triaxial["q_over_p"])
        ax[2].set(xlabel="axial strain (%)", ylabel="q / p", title="triaxial (docs/triaxial.md)")
    fig.tight_layout()
    fig.savefig(out / "demo_chain.png", dpi=120)
    print(f"figure -> {out / 'demo_chain.png'}")


if __name__ == "__main__":
    main()
