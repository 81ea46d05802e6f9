"""grains.PolySuperellipsoid against `grains props` / `grains mesh`, and its input checks."""
import re
import json
import pickle

import numpy as np
import pytest

import grains
from conftest import cli_error

SHAPES = [
    ([1.0, 0.8, 1.2, 0.9, 1.1, 0.7], 0.8, 1.3),
    ([0.5, 0.5, 0.3, 0.3, 0.2, 0.2], 1.0, 1.0),
    ([2.0, 1.0, 1.5, 0.5, 1.0, 0.25], 0.3, 1.8),
]


def shape_text(r, e1, e2):
    return ",".join(repr(float(x)) for x in [*r, e1, e2])


@pytest.mark.parametrize("r,e1,e2", SHAPES)
def test_props_equal_cli(cli, r, e1, e2):
    proc = cli("props", "--shape", shape_text(r, e1, e2), "--density", 2650)
    assert proc.returncode == 0, proc.stderr
    want = json.loads(proc.stdout)
    s = grains.PolySuperellipsoid(r, e1, e2)
    got = s.props(2650)
    assert set(got) == set(want)
    for k, v in want.items():
        if k == "aabb":
            for side in ("min", "max"):
                np.testing.assert_array_equal(got[k][side], v[side])
        elif isinstance(v, str):
            assert got[k] == v
        else:
            np.testing.assert_array_equal(np.asarray(got[k]), np.asarray(v), err_msg=k)
    mp = s.mass_properties(2650)
    assert mp["mass"] == want["mass"]
    np.testing.assert_array_equal(mp["inertia"], want["inertia"])
    assert s.bounding_radius == want["bounding_radius"]
    assert s.surface_area == want["surface_area"]


def test_bad_shape_message_is_the_cli_s(cli):
    for text, args in [("1,1,1,1,1,-1,1,1", ([1, 1, 1, 1, 1, -1], 1, 1)),
                       ("1,1,1,1,1,1,2.5,1", ([1, 1, 1, 1, 1, 1], 2.5, 1)),
                       ("1,1,1,1,1,1,1,nan", ([1, 1, 1, 1, 1, 1], 1, float("nan"))),
                       ("1e300,1,1,1,1,1,1,1", ([1e300, 1, 1, 1, 1, 1], 1, 1)),
                       ("1,1,1,1,1,1,1.99,1", ([1, 1, 1, 1, 1, 1], 1.99, 1))]:
        # The CLI names its option; the message after it is the same.
        msg = re.sub(r'^--shape( "[^"]*")?: ', "", cli_error(cli("props", "--shape", text), "props"))
        with pytest.raises(grains.ShapeError) as e:
            grains.PolySuperellipsoid(*args)
        assert str(e.value) == msg
        assert isinstance(e.value, grains.Error) and isinstance(e.value, ValueError)
        with pytest.raises(grains.ShapeError) as e:
            grains.PolySuperellipsoid.parse(text)
        assert str(e.value) == msg


def test_bad_arrays_raise_value_error():
    s = grains.PolySuperellipsoid(*SHAPES[0])
    with pytest.raises(ValueError, match=r"radii must hold 6 numbers"):
        grains.PolySuperellipsoid([1, 1, 1], 1, 1)
    with pytest.raises(ValueError, match=r"radii must hold 6 numbers"):
        grains.PolySuperellipsoid(np.ones((2, 3)), 1, 1)
    with pytest.raises(ValueError, match=r"directions must be an \(N, 3\) array.*\(4, 2\)"):
        s.support(np.ones((4, 2)))
    with pytest.raises(ValueError, match=r"points must be an \(N, 3\) array"):
        s.inside(np.ones((2, 3, 3)))
    with pytest.raises(ValueError, match=r"directions\[1\] is not finite"):
        s.support([[1, 0, 0], [np.nan, 0, 0]])
    with pytest.raises(ValueError, match=r"points\[0\] is not finite"):
        s.inside([[np.inf, 0, 0]])
    with pytest.raises(ValueError, match="density"):
        s.mass_properties(density=-1)
    with pytest.raises(ValueError, match="density"):
        s.mass_properties(density=float("nan"))
    with pytest.raises(ValueError):
        s.mesh(0)
    with pytest.raises(ValueError):
        s.surface_points(0)
    with pytest.raises(TypeError):
        s.support("not an array")


def test_support_inside_surface_mesh_are_consistent():
    s = grains.PolySuperellipsoid(*SHAPES[0])
    rng = np.random.default_rng(3)
    d = rng.normal(size=(200, 3))
    x = s.support(d)
    assert x.shape == (200, 3)
    np.testing.assert_allclose(s.inside_outside(x), 1.0, atol=1e-9)
    v, f = s.mesh(8)
    assert v.shape == (24 * 64 + 2, 3) and f.shape == (48 * 64, 3) and f.dtype == np.uint32
    assert f.max() == len(v) - 1
    # Support is the furthest point along d: no mesh vertex (on the surface) beats it.
    assert np.all((v @ d.T).max(axis=0) <= np.einsum("ij,ij->i", x, d) + 1e-12)
    np.testing.assert_allclose(s.inside_outside(v), 1.0, atol=1e-9)
    p = s.surface_points(500, seed=4)
    assert p.shape == (500, 3)
    np.testing.assert_allclose(s.inside_outside(p), 1.0, atol=1e-6)
    np.testing.assert_array_equal(p, s.surface_points(500, seed=4))
    assert s.inside([0, 0, 0]) and not s.inside([3.0, 0, 0])
    assert s.support([0, 0, 1]).shape == (3,)
    n = s.normal(x)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)


def test_mesh_equals_cli_mesh(cli, tmp_path):
    r, e1, e2 = SHAPES[2]
    out = tmp_path / "cli.obj"
    proc = cli("mesh", "--shape", shape_text(r, e1, e2), "--resolution", 5, "-o", out)
    assert proc.returncode == 0, proc.stderr
    s = grains.PolySuperellipsoid(r, e1, e2)
    s.write_mesh(tmp_path / "py.obj", 5)
    assert (tmp_path / "py.obj").read_bytes() == out.read_bytes()
    lines = out.read_text().splitlines()
    v = np.array([[float(t) for t in l.split()[1:]] for l in lines if l.startswith("v ")])
    vm, fm = s.mesh(5)
    np.testing.assert_allclose(vm, v, rtol=1e-15, atol=1e-15)


def test_value_semantics():
    s = grains.PolySuperellipsoid(*SHAPES[1])
    assert s == grains.PolySuperellipsoid.from_params(s.params)
    assert pickle.loads(pickle.dumps(s)) == s
    assert s.kind == "ellipsoid"
    assert grains.PolySuperellipsoid.sphere(1.0).kind == "sphere"
    np.testing.assert_array_equal(s.radii, SHAPES[1][0])
    assert eval("grains." + repr(s)) == s
