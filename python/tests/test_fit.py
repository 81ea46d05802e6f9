"""read_scan, fit, fit_files and describe against `grains fit` and `grains describe`."""
import json

import numpy as np
import pytest

import grains
from conftest import cli_error, load_json


def test_read_scan(source):
    s = grains.read_scan(source / "data/scans/poly_noise1.ply")
    assert s.format == "ply" or s.format.lower() == "ply"
    assert s.points.shape == (len(s), 3) and s.faces.shape[1] == 3
    np.testing.assert_allclose(s.points, s.centred_points + s.offset)
    c = grains.read_scan(source / "data/scans/sphere_outliers.xyz")
    assert c.faces.shape == (0, 3) and not c.is_mesh


def test_scan_errors_are_the_cli_s(cli, tmp_path):
    missing = tmp_path / "missing.ply"
    proc = cli("describe", missing)
    cli_error(proc, "describe")
    with pytest.raises(grains.ScanError) as e:
        grains.read_scan(missing)
    assert f"grains describe: {e.value}" in proc.stderr.splitlines()
    with pytest.raises(grains.ScanError, match="only 3 points"):
        grains.make_scan(np.zeros((3, 3)) + np.arange(3)[:, None])
    with pytest.raises(ValueError, match=r"points must be an \(N, 3\) array"):
        grains.make_scan(np.zeros((20, 2)))
    with pytest.raises(ValueError, match=r"faces\[0\] refers to vertex 99"):
        grains.make_scan(np.random.default_rng(1).normal(size=(20, 3)), faces=[[0, 1, 99]])


@pytest.mark.parametrize("name,opts,cli_opts", [
    ("poly_noise1.ply", {}, []),
    ("sphere_outliers.xyz", {"loss": "huber", "max_points": 500}, ["--loss", "huber", "--max-points", 500]),
])
def test_fit_equals_cli(cli, source, tmp_path, name, opts, cli_opts):
    path = source / "data/scans" / name
    out = tmp_path / "lib.json"
    proc = cli("fit", path, "-o", out, "--threads", 1, "-q", *cli_opts)
    assert proc.returncode == 0, proc.stderr
    want = load_json(out)["particles"][0]
    r = grains.fit(grains.read_scan(path), **opts)
    np.testing.assert_array_equal(r.shape.radii, want["shape"]["r"])
    np.testing.assert_array_equal([r.shape.e1, r.shape.e2], want["shape"]["eps"])
    np.testing.assert_array_equal(r.centre, want["pose"]["centre"])
    # The library stores the quaternion normalised once more (to the last bit).
    np.testing.assert_allclose(r.orientation, want["pose"]["quaternion"], rtol=0, atol=4e-16)
    for k in ("rms_distance", "max_distance", "iterations", "converged", "final_cost", "std_errors", "undetermined"):
        assert r.report[k] == want["fit"][k], k
    # The uncertainties: a standard error per parameter, by name (docs/fit.md).
    assert set(r.report["std_errors"]) == {"rx+", "rx-", "ry+", "ry-", "rz+", "rz-", "e1", "e2",
                                           "cx", "cy", "cz", "wx", "wy", "wz"}
    assert all(v >= 0 for v in r.report["std_errors"].values())

    assert grains.fit(path, **opts).shape == r.shape
    lib, failures = grains.fit_files([path], threads=1, **opts)
    assert not failures and len(lib) == 1
    p = lib[0]
    assert p.id == want["id"] and p.shape == r.shape
    np.testing.assert_array_equal(p.orientation, want["pose"]["quaternion"])
    np.testing.assert_array_equal(p.centre, want["pose"]["centre"])
    assert set(p.descriptors) == set(want["descriptors"])


def test_fit_points_and_options():
    truth = grains.PolySuperellipsoid([1.0, 0.7, 0.8, 0.6, 0.5, 0.4], 0.8, 1.2)
    pts = truth.surface_points(1500, seed=2) + [10.0, -3.0, 2.0]
    r = grains.fit(pts, max_points=600)
    assert r.report["rms_distance"] < 1e-3
    assert abs(r.shape.mass_properties()["volume"] / truth.mass_properties()["volume"] - 1) < 1e-2
    with pytest.raises(grains.FitError, match="ceres"):
        grains.fit(pts, solver="cplex")
    with pytest.raises(grains.FitError):
        grains.fit(pts, e_min=1.5, e_max=1.0)
    with pytest.raises(grains.FitError):
        grains.fit(pts[:5])
    with pytest.raises(ValueError, match=r"points\[3\] is not finite"):
        bad = pts.copy()
        bad[3, 1] = np.nan
        grains.fit(bad)


def test_fit_files_reports_failures(source, tmp_path):
    bad = tmp_path / "bad.xyz"
    bad.write_text("1 2 3\n")
    calls = []
    lib, failures = grains.fit_files([source / "data/scans/poly_noise1.ply", bad], threads=1,
                                     progress=lambda done, total: calls.append((done, total)))
    assert len(lib) == 1 and list(failures) == [str(bad)]
    assert calls == [(1, 2), (2, 2)]
    assert str(bad) in failures[str(bad)]


def test_describe_equals_cli(cli, source):
    path = source / "data/scans/poly_noise1.ply"
    proc = cli("describe", path, "--json")
    assert proc.returncode == 0, proc.stderr
    want = json.loads(proc.stdout)["grains"][0]["descriptors"]
    assert grains.describe(path) == want
    assert grains.describe(grains.read_scan(path)) == want
    shape = grains.PolySuperellipsoid([1, 1, 0.8, 0.8, 0.5, 0.5], 1.0, 1.0)
    with pytest.raises(TypeError, match="describe"):
        grains.describe(12)
    d = grains.describe(shape)
    assert d["source"] == "poly-superellipsoid" and abs(d["convexity"] - 1) < 1e-12
