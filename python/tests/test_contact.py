"""grains.contact against `grains contact` on the same pairs, bit for bit."""
import json

import numpy as np
import pytest

import grains


def random_pairs(n, seed):
    rng = np.random.default_rng(seed)
    shapes = [grains.PolySuperellipsoid(rng.uniform(0.5, 1.5, 6), *rng.uniform(0.3, 1.7, 2)) for _ in range(4)]
    a = [shapes[k] for k in rng.integers(0, 4, n)]
    b = [shapes[k] for k in rng.integers(0, 4, n)]
    pa = rng.normal(size=(n, 3)) * 0.1
    d = rng.normal(size=(n, 3))
    pb = pa + d / np.linalg.norm(d, axis=1)[:, None] * rng.uniform(1.0, 3.5, n)[:, None]
    qa, qb = rng.normal(size=(n, 4)), rng.normal(size=(n, 4))
    return a, pa, qa, b, pb, qb


def body(s, p, q):
    r = s.params
    return {"shape": {"r": list(r[:6]), "eps": list(r[6:])}, "position": list(p), "orientation": list(q)}


@pytest.mark.parametrize("method", ["hybrid", "gjk"])
def test_contact_equals_cli(cli, tmp_path, method):
    a, pa, qa, b, pb, qb = random_pairs(60, 5)
    pairs = tmp_path / "pairs.jsonl"
    with open(pairs, "w") as f:
        for k in range(len(a)):
            f.write(json.dumps({"a": body(a[k], pa[k], qa[k]), "b": body(b[k], pb[k], qb[k])}) + "\n")
    proc = cli("contact", "--pairs", pairs, "--method", method)
    assert proc.returncode == 0, proc.stderr
    want = [json.loads(l) for l in proc.stdout.splitlines()]
    got = grains.contact(a, pa, qa, b, pb, qb, method=method)
    assert got["touching"].any() and not got["touching"].all()
    for k, w in enumerate(want):
        assert got["touching"][k] == w["touching"]
        assert got["depth"][k] == w["depth"]
        for key in ("normal", "point_a", "point_b"):
            np.testing.assert_array_equal(got[key][k], w[key])
        assert got["iterations"][k] == w["iterations"] and got["support_calls"][k] == w["support_calls"]
        assert got["method"][k] == w["method"] and got["status"][k] == w["status"]

    warm = tmp_path / "warm.jsonl"
    warm.write_text(proc.stdout)
    proc = cli("contact", "--pairs", pairs, "--method", method, "--warm", warm)
    again = grains.contact(a, pa, qa, b, pb, qb, method=method, warm=got["normal"])
    np.testing.assert_array_equal(again["depth"], [json.loads(l)["depth"] for l in proc.stdout.splitlines()])


def test_contact_broadcasts_and_checks():
    s = grains.PolySuperellipsoid.sphere(1.0)
    q = [1, 0, 0, 0]
    r = grains.contact(s, [0, 0, 0], q, s, [[1.5, 0, 0], [2.5, 0, 0]], q)
    np.testing.assert_allclose(r["depth"], [0.5, -0.5])
    assert list(r["touching"]) == [True, False]
    with pytest.raises(ValueError, match="orientation_a\\[0\\] must be a nonzero finite quaternion"):
        grains.contact(s, [0, 0, 0], [0, 0, 0, 0], s, [1, 0, 0], q)
    with pytest.raises(ValueError, match="position_b has 3 rows for 2 pairs"):
        grains.contact([s, s], [0, 0, 0], q, s, np.ones((3, 3)), q)
    with pytest.raises(ValueError, match="position_a\\[0\\] is not finite"):
        grains.contact(s, [np.nan, 0, 0], q, s, [1, 0, 0], q)
    with pytest.raises(ValueError, match="position_b has no rows"):
        grains.contact(s, [0, 0, 0], q, s, np.zeros((0, 3)), q)
    with pytest.raises(ValueError, match="method"):
        grains.contact(s, [0, 0, 0], q, s, [1, 0, 0], q, method="epa")
    with pytest.raises(ValueError, match="bad tolerance"):
        grains.contact(s, [0, 0, 0], q, s, [1, 0, 0], q, eps_l=-1)
    with pytest.raises(TypeError):
        grains.contact("sphere", [0, 0, 0], q, s, [1, 0, 0], q)
