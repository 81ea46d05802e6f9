"""grains: poly-superellipsoid grains from Python (docs/python.md).

Shapes (PolySuperellipsoid), scans (read_scan, make_scan), fitting (fit, fit_files),
descriptors (describe), particle libraries (Library, generate_library), contact detection
(contact) and DEM scenes (Scene), with NumPy arrays in and out. Bad input raises a
grains.Error (a ValueError) subclass carrying the message the CLI prints.
"""
import csv as _csv
import os as _os

import numpy as _np

from ._core import *  # noqa: F401,F403
from ._core import __version__  # noqa: F401


def read_csv(path):
    """A CSV file with a header row as a dict {column: array}: numeric columns as float64
    arrays, others as arrays of str. Raises FileNotFoundError for a missing file and
    grains.Error for a ragged row (naming the file and line)."""
    with open(path, newline="") as f:
        rows = list(_csv.reader(line for line in f if not line.startswith("#")))
    if not rows:
        raise Error(f"{path}: empty file, expected a header row")  # noqa: F405
    header, body = rows[0], rows[1:]
    for k, r in enumerate(body):
        if len(r) != len(header):
            raise Error(f"{path}: line {k + 2}: {len(r)} fields for {len(header)} columns")  # noqa: F405
    out = {}
    for c, name in enumerate(header):
        col = [r[c] for r in body]
        try:
            out[name] = _np.array(col, dtype=float)
        except ValueError:
            out[name] = _np.array(col, dtype=str)
    return out


def read_series(run_dir):
    """series.csv of a run folder (`grains run -o RUN_DIR` or Scene(out=RUN_DIR)) as a dict
    of arrays, one per column (docs/output.md)."""
    return read_csv(_os.path.join(run_dir, "series.csv"))


def read_triaxial(run_dir, file="triaxial.csv"):
    """The triaxial record of a run folder (the triaxial effect's `file`, default
    triaxial.csv) as a dict of arrays (docs/triaxial.md)."""
    return read_csv(_os.path.join(run_dir, file))


def read_coordination(run_dir):
    """coordination.csv of a run folder (per stage end: histogram of coordination numbers)."""
    return read_csv(_os.path.join(run_dir, "coordination.csv"))


def _snapshot(self):
    """Copies of the particle state, rows in the order of the stable particle ids (safe to
    keep across steps, unlike the views): a dict with ids, positions, velocities,
    angular_velocities, forces, torques, orientations ([x, y, z, w]), masses, radii."""
    ids = self.ids
    order = _np.argsort(ids, kind="stable")
    out = {"ids": _np.array(ids)[order]}
    for name in ("positions", "velocities", "angular_velocities", "forces", "torques", "orientations", "masses",
                 "radii"):
        out[name] = _np.array(getattr(self, name))[order]
    return out


Scene.snapshot = _snapshot  # noqa: F405
