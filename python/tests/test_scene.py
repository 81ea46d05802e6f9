"""grains.Scene against `grains run`: the same files bit for bit whether run at once, stage by
stage, step by step, or interrupted and resumed; views, the GIL, Ctrl-C and errors."""
import _thread
import threading

import numpy as np
import pytest

import grains
from conftest import cli_error

SCENE = "python/tests/data/two_stages.toml"
FILES = ("series.csv", "coordination.csv", "checkpoint.bin")


@pytest.fixture(scope="module")
def reference(cli, source, tmp_path_factory):
    """The CLI's run folder of the test scene."""
    out = tmp_path_factory.mktemp("cli") / "run"
    proc = cli("run", source / SCENE, "-o", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    return out


def same_files(a, b, files=FILES):
    for f in files:
        assert (a / f).read_bytes() == (b / f).read_bytes(), f


def test_run_equals_cli(source, reference, tmp_path):
    s = grains.Scene(source / SCENE, out=tmp_path / "run")
    assert s.stage_names == ["fall", "settle"] and s.n_particles == 27
    s.run()
    assert s.finished and s.step_count == 2000
    same_files(reference, tmp_path / "run", FILES + ("log.txt",))


def test_stage_by_stage_and_step_by_step_equal_one_run(source, reference, tmp_path):
    s = grains.Scene(source / SCENE, out=tmp_path / "a")
    s.run_stage()
    assert s.stage_index == 1 and s.step_count == 1500 and not s.finished
    s.run_stage()
    assert s.finished
    same_files(reference, tmp_path / "a", FILES + ("log.txt",))

    s = grains.Scene(source / SCENE, out=tmp_path / "b")
    while not s.finished:
        s.step(137)  # pauses inside stages and across the stage end
    assert s.step_count == 2000
    same_files(reference, tmp_path / "b", FILES + ("log.txt",))

    # A pause on a stage's last step ends the stage.
    s = grains.Scene(source / SCENE, out=tmp_path / "c")
    s.step(1500)
    assert s.stage_index == 1 and s.stage_step == 0
    s.step(500)
    assert s.finished and s.step_count == 2000
    same_files(reference, tmp_path / "c", FILES + ("log.txt",))


def test_overrides_equal_cli_set(cli, source, tmp_path):
    proc = cli("run", source / SCENE, "-o", tmp_path / "cli", "--no-progress",
               "--set", "stages[1].stop.steps=100", "--set", "particles[0].lattice=[2, 2, 2]",
               "--set", 'stages[0].name="drop"')
    assert proc.returncode == 0, proc.stderr
    s = grains.Scene(source / SCENE, out=tmp_path / "py",
                     set={"stages[1].stop.steps": 100, "particles[0].lattice": [2, 2, 2], "stages[0].name": "drop"})
    assert s.n_particles == 8 and s.stage_names[0] == "drop"
    s.run()
    same_files(tmp_path / "cli", tmp_path / "py")


def test_callback_sees_views(source):
    s = grains.Scene(source / SCENE)
    seen = []
    sorted_once = []

    def cb(scene):
        x = scene.positions
        assert x.shape == (27, 3) and not x.flags.writeable and not x.flags.owndata
        assert scene.velocities.flags.writeable and not scene.forces.flags.writeable
        assert scene.orientations.shape == (27, 4) and scene.rotations.shape == (27, 3, 3)
        # Storage order [x, y, z, w], unit; the rotation matrices are orthonormal.
        np.testing.assert_allclose(np.linalg.norm(scene.orientations, axis=1), 1, atol=1e-12)
        r = scene.rotations
        np.testing.assert_allclose(r @ r.transpose(0, 2, 1), np.broadcast_to(np.eye(3), r.shape), atol=1e-12)
        # No copy: the same buffer twice between steps.
        assert scene.positions.__array_interface__["data"][0] == x.__array_interface__["data"][0]
        c = scene.contacts
        n = len(c["i"])
        assert c["force"].shape == (n, 3) and c["touching"].shape == (n,)
        t = c["touching"] == 1
        np.testing.assert_allclose(np.linalg.norm(c["force"][t], axis=1), c["fn"][t], rtol=0.5)
        ids = scene.ids
        if not np.array_equal(ids, np.arange(27)):
            sorted_once.append(scene.step_count)
        seen.append((scene.step_count, dict(zip(ids.tolist(), np.array(x).tolist()))))

    s.run(cb, every=100)
    assert [k for k, _ in seen] == list(range(100, 2001, 100))
    assert sorted_once, "the scene was meant to re-sort its particles"
    assert sum(t for t in s.contacts["touching"]) > 0


def test_pause_from_callback_and_writeable_velocities(source):
    s = grains.Scene(source / SCENE)
    s.run(lambda scene: scene.step_count < 300, every=100)
    assert s.step_count == 300 and not s.finished
    s.velocities[:] = 0
    assert np.all(s.velocities == 0)
    s.step(1)
    assert s.step_count == 301


def test_gil_is_released(source):
    s = grains.Scene(source / SCENE, set={"stages[0].stop.steps": 4000})
    done = threading.Event()
    count = [0]

    def spin():
        while not done.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count[0]
        s.run()
        during = count[0] - before
    finally:
        done.set()
        t.join()
    assert during > 1000, during


def test_ctrl_c_checkpoints_and_resume_is_bit_identical(source, reference, tmp_path):
    s = grains.Scene(source / SCENE, out=tmp_path / "run")

    def cb(scene):
        if scene.step_count == 700:
            _thread.interrupt_main()

    with pytest.raises(KeyboardInterrupt):
        s.run(cb, every=100)
    stopped = s.step_count
    assert 700 <= stopped < 1500
    assert (tmp_path / "run" / "checkpoint.bin").exists()
    del s
    r = grains.Scene(source / SCENE, out=tmp_path / "run", resume=tmp_path / "run" / "checkpoint.bin")
    assert r.step_count == stopped and r.stage_index == 0
    r.run()
    same_files(reference, tmp_path / "run", ("series.csv", "coordination.csv", "checkpoint.bin"))


def test_callback_exception_propagates(source):
    s = grains.Scene(source / SCENE)

    def cb(scene):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        s.run(cb, every=50)
    assert s.step_count == 50
    s.step(10)
    assert s.step_count == 60


def test_series_readers(source, reference):
    series = grains.read_series(reference)
    want = np.loadtxt(reference / "series.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(series["step"], want[:, 1])
    np.testing.assert_array_equal(series["kinetic_total"], want[:, 5])
    # The bed's void ratio (below its free surface, docs/scene.md) beside the container's.
    header = (reference / "series.csv").read_text().splitlines()[0].split(",")
    assert header[header.index("void_ratio") + 1] == "bed_void_ratio"
    assert np.all(series["bed_void_ratio"] > 0)
    z = grains.read_coordination(reference)
    assert set(z["stage"]) == {0.0, 1.0}


def test_scene_errors_are_the_cli_s(cli, source, tmp_path):
    msg = cli_error(cli("run", source / SCENE, "--set", "time.dtt=1", "-o", tmp_path / "x"), "run")
    with pytest.raises(grains.SceneError) as e:
        grains.Scene(source / SCENE, set={"time.dtt": 1})
    assert str(e.value) == msg
    msg = cli_error(cli("run", tmp_path / "none.toml", "-o", tmp_path / "x"), "run")
    with pytest.raises(grains.SceneError) as e:
        grains.Scene(tmp_path / "none.toml")
    assert str(e.value) == msg
    bad = tmp_path / "bad.bin"
    bad.write_bytes(b"not a checkpoint")
    msg = cli_error(cli("run", source / SCENE, "--resume", bad, "-o", tmp_path / "x"), "run")
    with pytest.raises(grains.CheckpointError) as e:
        grains.Scene(source / SCENE, resume=bad)
    assert str(e.value) == msg
    with pytest.raises(TypeError, match="no TOML form"):
        grains.Scene(source / SCENE, set={"time.dt": object()})
    s = grains.Scene(source / SCENE)
    with pytest.raises(ValueError):
        s.step(-1)
    with pytest.raises(ValueError):
        s.run(every=0)


def test_ctrl_c_without_callback(source):
    # A long run (minutes without the interrupt): the signal is seen within ~50 ms.
    s = grains.Scene(source / SCENE, set={"stages[0].stop.steps": 10_000_000})
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            s.run()
    finally:
        timer.cancel()
    assert 0 < s.step_count < 10_000_000 and not s.finished


def by_id(scene):
    snap = scene.snapshot()
    assert np.array_equal(snap["ids"], np.arange(scene.n_particles))
    return snap["positions"], snap["velocities"], snap["orientations"], snap["forces"]


def test_checkpoint_to_a_path_resumes_bit_identically(source, tmp_path):
    whole = grains.Scene(source / SCENE)
    whole.run()
    s = grains.Scene(source / SCENE)
    s.step(700)
    s.checkpoint(tmp_path / "cp.bin")
    with pytest.raises(ValueError, match="no run folder"):
        s.checkpoint()
    r = grains.Scene(source / SCENE, resume=tmp_path / "cp.bin")
    assert r.step_count == 700
    r.run()
    for a, b in zip(by_id(whole), by_id(r)):
        np.testing.assert_array_equal(a, b)
