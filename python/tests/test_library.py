"""Libraries: generate / write / read / export against `grains library`, records and arrays."""
import numpy as np
import pytest

import grains
from conftest import cli_error


@pytest.mark.parametrize("args,kwargs", [
    (["--preset", "table1-poly", "-n", 20, "--seed", 7], dict(count=20, seed=7, preset="table1-poly")),
    (["--preset", "table2-super", "-n", 15, "--gsd", "GSD", "--e1", "0.6,1.2"],
     dict(count=15, preset="table2-super", gsd="GSD", e1=(0.6, 1.2))),
])
def test_generate_equals_cli(cli, source, tmp_path, args, kwargs):
    gsd = source / "data/gsd/ottawa_20_30.csv"
    args = [str(gsd) if a == "GSD" else a for a in args]
    kwargs = {k: (str(gsd) if v == "GSD" else v) for k, v in kwargs.items()}
    out = tmp_path / "cli.json"
    proc = cli("library", "generate", *args, "-o", out)
    assert proc.returncode == 0, proc.stderr
    lib = grains.generate_library(**kwargs)
    lib.write(tmp_path / "py.json")
    assert (tmp_path / "py.json").read_bytes() == out.read_bytes()

    back = grains.Library.read(out)
    assert len(back) == len(lib) and [p.id for p in back] == [p.id for p in lib]
    cli("library", "export", out, "-o", tmp_path / "cli.csv")
    back.export_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    assert back.to_csv() == (tmp_path / "cli.csv").read_text()


def test_records_and_arrays():
    lib = grains.generate_library(12, seed=3, preset="table2-poly", diameter=0.002)
    a = lib.to_arrays()
    assert a["radii"].shape == (12, 6) and a["eps"].shape == (12, 2) and a["inertia"].shape == (12, 3, 3)
    np.testing.assert_allclose(a["equivalent_diameter"], 0.002, rtol=1e-12)
    for k, p in enumerate(lib):
        assert a["id"][k] == p.id
        np.testing.assert_array_equal(a["radii"][k], p.shape.radii)
        assert a["volume"][k] == p.properties["volume"]
        np.testing.assert_array_equal(a["orientation"][k], p.orientation)
        assert p.fit is None and p.source == "generated"
    assert lib[-1].id == lib[len(lib) - 1].id and lib[lib[0].id].id == lib[0].id
    assert lib[0].id in lib and "nope" not in lib
    with pytest.raises(IndexError):
        lib[12]
    with pytest.raises(KeyError):
        lib["nope"]
    assert lib.info["preset"] == "table2-poly"
    d = lib.to_dict()
    again = grains.Library.from_dict(d)
    assert again.to_dict() == d


def test_library_from_fits_and_resampling(tmp_path):
    truth = grains.PolySuperellipsoid([1.0, 0.7, 0.8, 0.6, 0.5, 0.4], 0.8, 1.2)
    lib = grains.Library()
    lib.append("a", grains.fit(truth.surface_points(800, seed=1), max_points=400), source="synthetic")
    with pytest.raises(ValueError, match="already"):
        lib.append("a", grains.fit(truth.surface_points(800, seed=2), max_points=400))
    lib.write(tmp_path / "fitted.json")
    back = grains.Library.read(tmp_path / "fitted.json")
    assert back[0].fit["n_points"] == 800
    r = grains.generate_library(5, from_=back, diameter=0.01)
    assert all(p.source == "resampled:a" for p in r)
    r2 = grains.generate_library(5, from_=tmp_path / "fitted.json", diameter=0.01)
    assert r2.to_dict()["particles"] == r.to_dict()["particles"]


def test_library_errors_are_the_cli_s(cli, tmp_path):
    msg = cli_error(cli("library", "generate", "--preset", "table9", "-o", tmp_path / "x.json"), "library")
    with pytest.raises(grains.LibraryError) as e:
        grains.generate_library(3, preset="table9")
    assert str(e.value) == msg
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "grains-library", "version": 1, "particles": [{"id": "x"}]}')
    msg = cli_error(cli("library", "export", bad, "-o", tmp_path / "x.csv"), "library")
    with pytest.raises(grains.LibraryError) as e:
        grains.Library.read(bad)
    assert str(e.value) == msg
    with pytest.raises(grains.LibraryError):
        grains.generate_library(3, e1=(1.5, 0.5))
    with pytest.raises(TypeError, match="e1"):
        grains.generate_library(3, e1="x")
    with pytest.raises(grains.LibraryError, match="not valid JSON"):
        grains.Library.from_dict({"format": float("nan")})
    assert not (tmp_path / "x.json").exists() and not (tmp_path / "x.csv").exists()
