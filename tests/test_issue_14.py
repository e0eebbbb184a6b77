"""Issue 14: nothing computed is lost, every error is a documented one, runs cross process
and thread boundaries. Tiny scenes only: the whole file runs in seconds."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import shallowsph as ss
from shallowsph.cli import main

xr = pytest.importorskip("xarray")
pytest.importorskip("netCDF4")


def pulse(dx=0.2, length=10.0):
    return ss.Scene(lo=(0.0,), hi=(length,), dx=dx,
                    eta=ss.shape("gaussian", center=[length / 2], width=1.0, amplitude=0.01))


def diverging():
    """A dam break the summation scheme without viscosity blows up within a second."""
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=0.1,
                     eta=ss.shape("dam_break", position=5.0, left=5.0, right=0.0))
    return scene, dict(cfl=1.0, formulation="summation", viscosity="none")


# -- run files: checked up front, written as the run goes, kept when it stops ---------------
def test_a_missing_output_folder_is_refused_before_the_first_step(tmp_path):
    sim = ss.Simulation(pulse())
    with pytest.raises(ss.OutputError, match=r"folder .*nowhere.* does not exist") as info:
        sim.run(until=1.0, every=0.5, output=tmp_path / "nowhere" / "run.nc")
    assert isinstance(info.value, OSError)
    assert sim.steps == 0 and sim.time == 0.0
    with pytest.raises(ss.OutputError, match="is a folder"):
        sim.run(until=1.0, output=tmp_path)


def test_a_run_of_no_steps_checks_and_writes_its_output_as_a_run_to_now(tmp_path):
    """`run(steps=0, output=...)` returned before looking at the output (a missing folder
    passed silently): it is the run to the current time, which checks the path, writes the
    current state and calls the callback once."""
    sim = ss.Simulation(pulse())
    with pytest.raises(ss.OutputError, match="does not exist"):
        sim.run(steps=0, output=tmp_path / "nowhere" / "run.nc")
    seen = []
    sim.run(steps=0, output=tmp_path / "none.nc", callback=lambda s: seen.append(s.time))
    sim.run(until=0.0, output=tmp_path / "now.nc")
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(tmp_path / "none.nc") as none, xr.open_dataset(tmp_path / "now.nc") as now:
        assert none.sizes == now.sizes and none.sizes["time"] == 1
        assert np.array_equal(none.depth.values, now.depth.values)
    assert seen == [0.0] and sim.steps == 0


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="root writes into read-only folders")
def test_a_read_only_output_folder_is_refused_before_the_first_step(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        sim = ss.Simulation(pulse())
        with pytest.raises(ss.OutputError, match="not writable"):
            sim.run(until=1.0, output=folder / "run.nc")
        assert sim.steps == 0
    finally:
        folder.chmod(0o700)


@pytest.mark.skipif(not os.path.isdir("/sys/kernel"), reason="needs Linux's read-only /sys")
def test_a_folder_that_refuses_the_file_stops_the_run_before_the_first_step():
    # /sys takes no new files, even from root (for whom the folder looks writable).
    sim = ss.Simulation(pulse())
    with pytest.raises(ss.OutputError, match=r"/sys.*(not writable|no step was taken)"):
        sim.run(until=1.0, every=0.5, output="/sys/kernel/run.nc")
    assert sim.steps == 0


def test_snapshots_are_on_disk_while_the_run_goes(tmp_path):
    path = tmp_path / "run.nc"
    seen = []

    def look(sim):
        # Each snapshot is synced as it is taken: the file in progress holds all so far.
        part = tmp_path / "run.nc.part"
        with xr.open_dataset(part) as ds:
            seen.append(ds.sizes["time"])
            assert ds.attrs["status"] == "running"

    sim = ss.Simulation(pulse())
    sim.run(until=1.0, every=0.25, output=path, callback=look)
    assert seen == [1, 2, 3, 4, 5]
    assert sorted(os.listdir(tmp_path)) == ["run.nc"]
    with xr.open_dataset(path) as ds:
        assert ds["time"].values.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
        assert ds.attrs["status"] == "complete" and ds.attrs["steps"] == sim.steps
        assert np.array_equal(ds["depth"].values[-1], sim.particles()["depth"])


def test_a_diverged_run_keeps_its_file_with_the_reason(tmp_path):
    scene, options = diverging()
    sim = ss.Simulation(scene, **options)
    path = tmp_path / "run.nc"
    g = ss.Gauges([[2.0], [8.0]], every=0.05)
    with pytest.raises(ss.SimulationDiverged):
        sim.run(until=50.0, every=0.02, output=path, gauges=g)
    with xr.open_dataset(path) as ds:
        assert ds.attrs["status"].startswith("diverged: ")
        assert ds["time"].values[-1] <= sim.time and ds.sizes["time"] >= 2
        assert ds.sizes["gauge_time"] == len(g.t)
    assert not (tmp_path / "run.nc.part").exists()


def test_an_interrupted_or_failing_callback_keeps_the_file(tmp_path):
    def stop(sim):
        if sim.time >= 0.5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ss.Simulation(pulse()).run(until=2.0, every=0.25, output=tmp_path / "a.nc", callback=stop)
    with xr.open_dataset(tmp_path / "a.nc") as ds:
        assert ds["time"].values.tolist() == [0.0, 0.25, 0.5]
        assert ds.attrs["status"] == "interrupted at t = 0.5 s"

    def fail(sim):
        if sim.time >= 0.25:
            raise ZeroDivisionError("in the user's callback")

    with pytest.raises(ZeroDivisionError):
        ss.Simulation(pulse()).run(until=2.0, every=0.25, output=tmp_path / "b.nc", callback=fail)
    with xr.open_dataset(tmp_path / "b.nc") as ds:
        assert ds.sizes["time"] == 2 and "ZeroDivisionError" in ds.attrs["status"]
    assert sorted(os.listdir(tmp_path)) == ["a.nc", "b.nc"]


def test_a_folder_deleted_during_the_run_stops_it_at_the_next_snapshot(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()

    def remove(sim):
        if sim.time >= 0.25:
            for f in folder.iterdir():
                f.unlink()
            folder.rmdir()

    sim = ss.Simulation(pulse())
    with pytest.raises(ss.OutputError, match="the file was removed during the run"):
        sim.run(until=5.0, every=0.25, output=folder / "run.nc", callback=remove)
    assert sim.time == 0.5  # not 5 s of computing into a file that is gone


def test_a_full_disk_keeps_the_snapshots_written_before(tmp_path):
    # A file-size limit makes writes fail as a full disk does (EFBIG instead of ENOSPC).
    script = textwrap.dedent(f"""
        import resource, signal
        import shallowsph as ss
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        scene = ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.02,
                         eta=ss.shape("gaussian", center=[10.0], width=1.0, amplitude=0.01))
        sim = ss.Simulation(scene)
        resource.setrlimit(resource.RLIMIT_FSIZE,
                           (150_000, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
        try:
            sim.run(until=2.0, every=0.05, output={str(tmp_path / "run.nc")!r})
        except ss.OutputError as exc:
            print("OutputError:", exc)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert "OutputError:" in done.stdout, done.stdout + done.stderr
    assert "keeps the" in done.stdout
    kept = int(done.stdout.split("keeps the ")[1].split()[0])
    assert kept >= 2
    assert os.listdir(tmp_path) == ["run.nc"]  # no .part left behind
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        t = ds["time"].values
        assert t[:kept].tolist() == pytest.approx([0.05 * k for k in range(kept)])
        assert np.all(np.isfinite(ds["depth"].values[:kept]))


def test_memory_stays_bounded_with_many_snapshots(tmp_path):
    import tracemalloc

    sim = ss.Simulation(pulse(dx=0.01))  # 1000 particles: a snapshot is about 70 kB
    tracemalloc.start()
    try:
        sim.run(until=0.5, every=0.01, output=tmp_path / "run.nc")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert ds.sizes["time"] == 51
        frame = sum(v.nbytes for v in ds.isel(time=0).variables.values())
    assert peak < 12 * frame  # held in memory it would be 51 frames


def test_write_netcdf_leaves_no_part_file_when_it_fails(tmp_path, monkeypatch):
    sim = ss.Simulation(pulse())
    rec = ss.io.Recorder(sim)
    rec.snapshot()
    ds = rec.to_dataset()

    def broken(self, path, *args, **kwargs):
        with open(path, "wb") as f:
            f.write(b"half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    with pytest.raises(ss.OutputError, match="No space left"):
        ss.io.write_netcdf(ds, tmp_path / "run.nc")
    assert os.listdir(tmp_path) == []


# -- the CLI -----------------------------------------------------------------------------
SCENE = """
[scene]
lo = [0.0]
hi = [10.0]
dx = 0.2

[scene.eta]
shape = "gaussian"
center = [5.0]
width = 1.0
amplitude = 0.01

[run]
until = 0.5
every = 0.25
gauges = { points = [[2.0], [8.0]], names = ["west", "east"] }
"""

DIVERGING = """
[scene]
lo = [0.0]
hi = [10.0]
dx = 0.1
depth = 0.1
eta = { shape = "dam_break", position = 5.0, left = 5.0, right = 0.0 }

[simulation]
cfl = 1.0
formulation = "summation"
viscosity = "none"

[run]
until = 50.0
every = 0.02
"""


def test_cli_keeps_the_output_of_a_diverged_run(tmp_path, capsys):
    scene = tmp_path / "bad.toml"
    scene.write_text(DIVERGING)
    out = tmp_path / "bad.nc"
    assert main(["run", str(scene), "--out", str(out), "--plot", "", "--no-progress"]) == 1
    captured = capsys.readouterr()
    assert "diverged" in captured.err and str(out) in captured.out
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"].startswith("diverged") and ds.sizes["time"] >= 2


def test_cli_refuses_a_missing_output_folder_before_running(tmp_path, capsys):
    scene = tmp_path / "a.toml"
    scene.write_text(SCENE)
    assert main(["run", str(scene), "--out", str(tmp_path / "no" / "a.nc")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "no" in err
    assert main(["run", "--out", str(tmp_path / "no" / "a.nc")]) == 2  # the built-in scene


def test_cli_set_overrides_any_key(tmp_path, capsys):
    scene = tmp_path / "a.toml"
    scene.write_text(SCENE)
    out = tmp_path / "a.nc"
    assert main(["run", str(scene), "--set", "scene.dx=0.1", "--set", "run.every=0.5",
                 "--set", "scene.eta.amplitude=0.02", "--set", "simulation.kernel=cubic_spline",
                 "--set", "scene.boundaries.x+={ width = 1.0 }",
                 "--out", str(out), "--plot", "", "--no-progress"]) == 0
    with xr.open_dataset(out) as ds:
        assert ds["time"].values.tolist() == [0.0, 0.5]
        assert ds.sizes["particle"] == 110  # 100 + a 1 m layer at dx = 0.1
        assert ds["eta"].values[0].max() == pytest.approx(0.02, rel=1e-2)
        again = ss.io.scene_file(ds)
        assert again.simulation["kernel"] == "cubic_spline"
        # The gauge names are the gauge coordinate.
        assert ds.gauge_eta.sel(gauge="west").shape == (ds.sizes["gauge_time"],)
    capsys.readouterr()
    assert main(["check", str(scene), "--set", "scene.dx"]) == 2
    assert "KEY=VALUE" in capsys.readouterr().err
    assert main(["check", str(scene), "--set", "scene.lo.3=1.0"]) == 2
    assert "index it with 0 to 0" in capsys.readouterr().err
    assert main(["run", "--set", "scene.dx=0.1"]) == 2


@pytest.mark.parametrize("change, key", [
    ("--set=run.gauges.points=[[50.0]]", "run.gauges"),
    ("--set=scene.gravity=1e39", "would take about"),
    ("--set=run.output='nowhere/a.nc'", "does not exist"),
    ("--set=scene.eta.amplitude=-1.5", "scene"),
    ("--set=simulation.threads=two", "threads"),
    ("--set=simulation.kernel=wendland", "kernel"),
])
def test_check_makes_every_check_run_makes(tmp_path, capsys, change, key):
    scene = tmp_path / "a.toml"
    scene.write_text(SCENE)
    assert main(["check", str(scene)]) == 0
    capsys.readouterr()
    assert main(["check", str(scene), change]) == 2
    err = capsys.readouterr().err
    assert "a.toml" in err and key in err and "Traceback" not in err
    out = [] if "output" in change else ["--out", ""]
    assert main(["run", str(scene), change, *out, "--plot", ""]) == 2


# -- checkpoints: a damaged file is always a CheckpointError ------------------------------
@pytest.fixture
def checkpoint(tmp_path):
    sim = ss.Simulation(ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.1))
    sim.run(until=0.1)
    path = tmp_path / "run.ckpt"
    sim.save(path)
    return path


def _rewrite(src, dst, change):
    """A copy of the checkpoint archive ``src`` with ``change(name, bytes) -> (name, bytes)``
    applied to each member, as a valid zip (so only the shallowsph checks can refuse it)."""
    import zipfile

    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for info in a.infolist():
            name, data = change(info.filename, a.read(info))
            if name is not None:
                b.writestr(name, data)


def test_every_flipped_header_byte_is_a_checkpoint_error(checkpoint, tmp_path):
    import zipfile

    data = checkpoint.read_bytes()
    with zipfile.ZipFile(checkpoint) as archive:
        members = archive.infolist()
    # Each member's zip header and npy header, and the central directory at the end.
    offsets = {o for info in members[:4]
               for o in range(info.header_offset, info.header_offset + 30 + 9 + 128)}
    offsets |= set(range(data.find(b"PK\x01\x02"), len(data), 3))
    bad = tmp_path / "bad.ckpt"
    reference = ss.Simulation.load(checkpoint).particles()
    outcomes = set()
    for i in sorted(offsets):
        flipped = bytearray(data)
        flipped[i] ^= 0xFF
        bad.write_bytes(bytes(flipped))
        try:
            loaded = ss.Simulation.load(bad)
        except ss.CheckpointError:
            outcomes.add("refused")
            continue
        # A flip the formats ignore (a timestamp, a comment length) loads the same state.
        p = loaded.particles()
        assert all(np.array_equal(p[k], reference[k]) for k in p), i
        outcomes.add("same")
    assert "refused" in outcomes


@pytest.mark.parametrize("case, match", [
    ("huge", r"claims \(100000000000,\)"),
    ("header", "corrupt"),
    ("objects", "Python objects"),
    ("missing", "still_depth"),
    ("nan time", "time must be a finite number"),
    ("steps", "step count"),
])
def test_forged_archives_are_refused_before_allocating(checkpoint, tmp_path, case, match):
    import json

    def change(name, data):
        if case == "huge" and name == "depth.npy":
            header = np.lib.format.header_data_from_array_1_0(np.zeros(20))
            header["shape"] = (10**11,)
            buffer = __import__("io").BytesIO()
            np.lib.format.write_array_header_1_0(buffer, header)
            return name, buffer.getvalue() + data[-160:]
        if case == "header" and name == "depth.npy":
            return name, data.replace(b"'descr'", b"'descr", 1)  # an unterminated string
        if case == "objects" and name == "depth.npy":
            return name, data.replace(b"'<f8'", b"'|O' ", 1)
        if case == "missing" and name == "still_depth.npy":
            return None, None
        if name == "meta.npy" and case in ("nan time", "steps"):
            array = np.lib.format.read_array(__import__("io").BytesIO(data))
            meta = json.loads(array.tobytes())
            if case == "nan time":
                meta["scalars"]["time"] = float("nan")
            else:
                meta["scalars"]["steps"] = 2.5
            buffer = __import__("io").BytesIO()
            np.lib.format.write_array(buffer, np.frombuffer(json.dumps(meta).encode(), np.uint8))
            return name, buffer.getvalue()
        return name, data

    bad = tmp_path / "forged.ckpt"
    _rewrite(checkpoint, bad, change)
    with pytest.raises(ss.CheckpointError, match=match):
        ss.Simulation.load(bad)


def test_a_npy_file_is_refused_with_what_a_checkpoint_is(tmp_path):
    np.save(tmp_path / "state.npy", np.zeros(3))
    with pytest.raises(ss.CheckpointError, match=r"single NumPy array \(\.npy\)"):
        ss.Simulation.load(tmp_path / "state.npy")


def test_a_diverged_state_without_rollback_is_not_saved(tmp_path):
    scene, options = diverging()
    sim = ss.Simulation(scene, rollback=False, **options)
    with pytest.raises(ss.SimulationDiverged):
        sim.run(until=50.0)
    with pytest.raises(ss.CheckpointError, match="rollback=False.*diverged"):
        sim.save(tmp_path / "run.ckpt")
    assert not (tmp_path / "run.ckpt").exists()
    # Nor does a run go on from it (it took a few more steps of garbage and diverged again).
    steps = sim.steps
    with pytest.raises(ss.SimulationDiverged, match="no run can continue"):
        sim.run(until=60.0)
    assert sim.steps == steps
    # With the rollback copy the last good state saves and loads.
    kept = ss.Simulation(scene, **options)
    with pytest.raises(ss.SimulationDiverged):
        kept.run(until=50.0)
    kept.save(tmp_path / "good.ckpt")
    assert ss.Simulation.load(tmp_path / "good.ckpt").time == kept.time


def test_load_refuses_a_scene_of_another_dimension_or_size(checkpoint):
    with pytest.raises(ss.CheckpointError, match="1D run of 20 particles, the scene has 2D"):
        ss.Simulation.load(checkpoint, scene=ss.Scene(lo=(0.0, 0.0), hi=(2.0, 2.0), dx=0.1))
    with pytest.raises(ss.CheckpointError, match="20 particles.*40 particles"):
        ss.Simulation.load(checkpoint, scene=ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.05))
    with pytest.raises(ss.CheckpointError, match="gravity"):
        ss.Simulation.load(checkpoint, scene=ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.1, gravity=1.6))
    with pytest.raises(TypeError, match="scene"):
        ss.Simulation.load(checkpoint, scene="scene.toml")
    same = ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.1, depth=lambda p: np.ones(len(p)))
    assert ss.Simulation.load(checkpoint, scene=same).time == 0.1


# -- bad input: refused up front, the argument named ---------------------------------------
def line(**kwargs):
    return ss.Scene(**{**dict(lo=(0.0,), hi=(2.0,), dx=0.1), **kwargs})


def plane(**kwargs):
    return ss.Scene(**{**dict(lo=(0.0, 0.0), hi=(1.0, 1.0), dx=0.1), **kwargs})


@pytest.mark.parametrize("make, error, match", [
    (lambda: line(eta=0.1 + 0.1j).initial_state(), TypeError, "`eta` gave complex"),
    (lambda: line(eta=lambda p: (1 + 1j) * 0.01 * p[:, 0]).initial_state(), TypeError,
     "`eta` gave complex"),
    (lambda: line(velocity=lambda p: np.ones((len(p), 1)) * 1j).initial_state(), TypeError,
     "`velocity` gave complex"),
    (lambda: line(eta="0.1").initial_state(), TypeError, "`eta` must be real numbers.*string"),
    (lambda: line(eta=lambda p: np.array(["a"] * len(p))).initial_state(), TypeError,
     "`eta` must give real numbers"),
    (lambda: line(lo="0", hi="2"), TypeError, "`lo` must be a sequence of numbers"),
    (lambda: line(lo=("0",)), TypeError, "`lo` must be a sequence of numbers"),
    (lambda: line(hi=(10**400,)), ValueError, r"`hi\[0\]` must be a finite number"),
    (lambda: ss.AbsorbingLayer("3"), TypeError, "`width` must be a number"),
    (lambda: ss.AbsorbingLayer(True), TypeError, "`width` must be a number"),
    (lambda: ss.AbsorbingLayer(1.0, depth_out="1"), TypeError, "`depth_out`"),
    (lambda: ss.AbsorbingLayer(1.0, velocity_out="00"), TypeError, "`velocity_out` must be a "
     "sequence"),
    (lambda: ss.AbsorbingLayer(1.0, velocity_out=("0", 1.0)), TypeError, r"`velocity_out\[0\]`"),
    (lambda: plane(velocity=lambda p: np.ones((len(p), 1))).initial_state(), ValueError,
     r"`velocity` must return an array of shape \(100, 2\).*got \(100, 1\)"),
    (lambda: line(velocity=lambda p: np.zeros(len(p))).initial_state(), ValueError,
     "one column per axis"),
    (lambda: line(eta=lambda p: 0.01).initial_state(), ValueError,
     r"`eta` must return an array of shape \(20,\).*got \(\)"),
    (lambda: line(eta=lambda p: 0.01 * np.exp(-p[0] ** 2)).initial_state(), ValueError,
     r"got \(1,\).*p\[:, 0\]"),
    (lambda: ss.Simulation(line(eta=1.7e308)), ValueError, "too large for float64.*`eta`"),
    (lambda: ss.Simulation(line(eta=lambda p: np.full(len(p), 1e300))), ValueError,
     "too large for float64"),
    (lambda: ss.Simulation(line(velocity=lambda p: np.full((len(p), 1), 1e200))), ValueError,
     r"velocity \(1e\+200 m/s"),
    (lambda: ss.Simulation(plane(velocity=lambda p: np.full((len(p), 2), 1e200))), ValueError,
     "too large for float64"),
    (lambda: ss.Simulation(line(gravity=1e300)), ValueError, r"`gravity` \(1e\+300\)"),
    (lambda: ss.Simulation(line(gravity=1e30), precision="float32"), ValueError,
     "too large for float32"),
    (lambda: ss.Simulation(line(boundaries={"x+": ss.AbsorbingLayer(0.5, depth_out=1e300)})),
     ValueError, "depth_out"),
    (lambda: ss.Simulation(line(), threads=10**6), ValueError, "`threads` = 1000000 is more"),
    (lambda: ss.Simulation(line(), threads=2**64), ValueError, "`threads` = 1844"),
    (lambda: ss.Scene(lo=(0.0,), hi=(1.0,), dx=1e-300), ValueError,
     r"`dx` = 1e-300 m would put 1e\+300 particles"),
    (lambda: ss.Scene(lo=(-1e308,), hi=(1e308,), dx=1.0), ValueError, "inf particles"),
    (lambda: ss.Scene(lo=(0.0, 0.0), hi=(1e6, 1e6), dx=1e-3), ValueError,
     r"1e\+18 particles"),
])
def test_bad_input_is_refused_naming_the_argument(make, error, match):
    with pytest.raises(error, match=match) as info:
        make()
    assert len(str(info.value)) < 600  # no 300-digit numbers


@pytest.mark.parametrize("until, options", [(1.0, dict(cfl=1e-300)), (1.0, {})])
def test_a_run_that_could_never_end_is_refused(until, options):
    gravity = 1e39 if not options else 9.81
    sim = ss.Simulation(line(gravity=gravity), **options)
    with pytest.raises(ValueError, match=r"would take about .* steps.*steps=N"):
        sim.run(until=until)
    assert sim.steps == 0
    sim.run(until=until, steps=2)  # bounded: it runs
    assert sim.steps == 2


def test_run_arguments_of_the_wrong_type():
    sim = ss.Simulation(line())
    with pytest.raises(TypeError, match="`checkpoint_steps` must be an int"):
        sim.run(until=0.1, checkpoint="x.ckpt", checkpoint_steps=2.7)
    with pytest.raises(TypeError, match="`checkpoint_seconds` must be a number"):
        sim.run(until=0.1, checkpoint="x.ckpt", checkpoint_seconds="5")
    assert sim.steps == 0


BASE = SCENE


@pytest.mark.parametrize("old, new, match", [
    ("dx = 0.2", "dx = " + "9" * 400, "`dx` must be a finite number, got an integer of about"),
    ("dx = 0.2", "dx = " + "9" * 5000, "invalid TOML"),
    ("lo = [0.0]", "lo = [" + "9" * 400 + "]", r"`scene.lo` .*\.\.\."),
    ("lo = [0.0]", 'lo = ["0.0"]', "`scene.lo` must be a list of numbers"),
    ("lo = [0.0]", "lo = 0.0", "`scene.lo` must be a list of 1 or 2 numbers"),
    ("hi = [10.0]", "hi = [10.0, 5.0]", "`scene.lo` has 1 entry and `scene.hi` 2"),
    ("amplitude = 0.01", "amplitude = 1.7e308", "`scene`: the initial state is too large"),
    ("dx = 0.2", "dx = 0.2\ngravity = 1e300", "`scene`: the initial state is too large"),
    ("dx = 0.2", "dx = 1e-300", r"1e\+301 particles"),
    ("[run]", '[scene.boundaries]\n"x+" = { width = true }\n\n[run]', "`width` must be a number"),
    ("[run]", "[simulation]\nthreads = 4000\n\n[run]", "`simulation`: `threads` = 4000"),
    ("lo = [0.0]", "lo = " + "[" * 2000 + "]" * 2000, "nested too deeply"),
])
def test_scene_file_mistakes_are_scene_file_errors(tmp_path, capsys, old, new, match):
    assert old in BASE
    path = tmp_path / "bad.toml"
    path.write_text(BASE.replace(old, new, 1))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("shallowsph: error: ") and "bad.toml" in err
    assert len(err) < 800
    import re

    assert re.search(match, err), err


def test_a_binary_file_is_a_scene_file_error(tmp_path, capsys):
    path = tmp_path / "figure.toml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff")
    with pytest.raises(ss.SceneFileError, match="not a text"):
        ss.Scene.from_toml(path)
    assert main(["check", str(path)]) == 2
    assert "figure.toml" in capsys.readouterr().err


def test_a_path_with_an_equals_sign_is_a_path(tmp_path, monkeypatch):
    folder = tmp_path / "runs" / "dx=0.2"
    folder.mkdir(parents=True)
    (folder / "scene.toml").write_text(SCENE)
    monkeypatch.chdir(tmp_path)
    assert ss.Scene.from_toml("runs/dx=0.2/scene.toml").n_particles == 50
    assert ss.scenefile.load(str(folder / "scene.toml")).path == folder / "scene.toml"
    with pytest.raises(FileNotFoundError, match="no scene file"):
        ss.Scene.from_toml("runs/dx=0.1/scene.toml")
    assert ss.Scene.from_toml("[scene]\nlo = [0.0]\nhi = [1.0]\ndx = 0.1").n_particles == 10


# -- Simulation across processes and threads ----------------------------------------------
def _same(a, b):
    pa, pb = a.particles(), b.particles()
    return a.time == b.time and a.steps == b.steps and all(np.array_equal(pa[k], pb[k])
                                                           for k in pa)


@pytest.mark.parametrize("how", ["pickle", "deepcopy", "copy"])
def test_a_simulation_copies_and_pickles_through_its_checkpoint(how):
    import copy
    import pickle

    scene = ss.Scene(lo=(0.0,), hi=(5.0,), dx=0.1, boundaries={"x+": ss.AbsorbingLayer(0.5)},
                     eta=ss.shape("gaussian", center=[2.5], width=0.5, amplitude=0.05))
    sim = ss.Simulation(scene, precision="float32")
    sim.run(until=0.2)
    other = {"pickle": lambda s: pickle.loads(pickle.dumps(s)), "deepcopy": copy.deepcopy,
             "copy": copy.copy}[how](sim)
    assert other is not sim and other._sim is not sim._sim
    assert _same(sim, other) and other.user_options == sim.user_options
    assert other.initial_diagnostics["volume"] == sim.initial_diagnostics["volume"]
    # Independent: advancing one leaves the other; both continue bitwise alike.
    other.run(until=0.4)
    assert sim.time == 0.2
    sim.run(until=0.4)
    assert _same(sim, other)


def test_a_simulation_of_a_lambda_scene_deep_copies_but_does_not_pickle():
    import copy
    import pickle

    sim = ss.Simulation(line(eta=lambda p: 0.01 * p[:, 0]))
    assert _same(copy.deepcopy(sim), sim)
    with pytest.raises((pickle.PicklingError, AttributeError, TypeError)):
        pickle.dumps(sim)


def test_a_second_thread_gets_a_clear_error_while_a_run_is_in_progress():
    import threading

    sim = ss.Simulation(pulse())
    seen = {}

    def other_thread():
        for name, call in (("time", lambda: sim.time), ("particles", sim.particles),
                           ("len", lambda: len(sim)), ("depth_at", lambda: sim.depth_at([[1.0]])),
                           ("run", lambda: sim.run(until=2.0)), ("save", lambda: sim.save("x"))):
            seen["repr"] = repr(sim)  # never raises
            try:
                call()
                seen[name] = "ran"
            except ss.SimulationBusy as exc:
                seen[name] = str(exc)

    def callback(s):
        if s.time == 0.5:  # the run is in progress (in this thread) while the other tries
            worker = threading.Thread(target=other_thread, name="reader")
            worker.start()
            worker.join(timeout=30)
            assert s.time == 0.5 and len(s) == 50  # this thread may still use it

    sim.run(until=1.0, every=0.5, callback=callback)
    assert seen.pop("repr").startswith("Simulation(busy: run in thread 'MainThread'")
    assert set(seen) == {"time", "particles", "len", "depth_at", "run", "save"}
    for message in seen.values():
        assert "while Simulation.run is in progress in thread 'MainThread'" in message, message
        assert "called from thread 'reader'" in message
    assert "Already mutably borrowed" not in " ".join(seen.values())
    assert sim.time == 1.0 and sim.particles()["depth"].shape == (50,)  # free again
    assert issubclass(ss.SimulationBusy, ss.ShallowSphError)


# -- CF conventions -------------------------------------------------------------------------
def _check_cf(ds, feature_type):
    """The CF rules the run files promise, checked by hand (cf-xarray below reads them)."""
    assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["title"]
    assert ds.attrs["featureType"] == feature_type
    for name, var in ds.variables.items():
        attrs = var.attrs
        if attrs.get("standard_name") == "time":  # only for dates
            assert " since " in attrs["units"], name
        if "axis" in attrs:
            assert attrs["axis"] in ("X", "Y", "Z", "T"), name
            assert name in ds.coords, f"{name}: axis on a non-coordinate"
        if var.dtype.kind == "f":
            assert "units" in attrs, f"{name} has no units"
        assert attrs.get("long_name") or attrs.get("standard_name"), name
    roles = [var.attrs["cf_role"] for var in ds.variables.values() if "cf_role" in var.attrs]
    assert len(roles) == len(set(roles))
    return roles


def test_run_files_follow_cf(tmp_path):
    scene = plane(eta=ss.shape("gaussian", center=[0.5, 0.5], width=0.2, amplitude=0.01))
    sim = ss.Simulation(scene)
    g = ss.Gauges([[0.3, 0.5], [0.7, 0.5]], every=0.05, names=["west", "east"])
    sim.run(until=0.2, every=0.1, output=tmp_path / "run.nc", gauges=g)
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        roles = _check_cf(ds, "trajectory")
        assert sorted(roles) == ["timeseries_id", "trajectory_id"]
        assert ds["particle"].attrs["cf_role"] == "trajectory_id"
        assert ds["gauge"].attrs["cf_role"] == "timeseries_id"
        for name in ("time", "gauge_time"):
            assert ds[name].attrs == {"long_name": ds[name].attrs["long_name"], "units": "s",
                                      "axis": "T"}
            assert ds[name].dtype == np.float64  # not decoded as dates
        assert {"x", "y", "gauge_x", "gauge_y"} <= set(ds.coords)
        west = ds.gauge_eta.sel(gauge="west")
        assert np.array_equal(west.values, g.eta[:, 0])
        try:
            import cf_xarray  # noqa: F401  (in the test extra)
        except ImportError:
            pass
        else:
            assert ds.cf.axes == {"X": ["gauge_x", "x"], "Y": ["gauge_y", "y"],
                                  "T": ["gauge_time", "time"]}
            assert ds.cf.cf_roles == {"trajectory_id": ["particle"],
                                      "timeseries_id": ["gauge"]}
            assert sorted(ds.cf.standard_names["sea_surface_height_above_mean_sea_level"]) == [
                "eta", "gauge_eta"]
    gauges = g.to_dataset()
    assert _check_cf(gauges, "timeSeries") == ["timeseries_id"]
    assert gauges.gauge_depth.sel(gauge="east").shape == (len(g.t),)


# -- the guide's signatures are the code's --------------------------------------------------
GUIDE = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "user-guide.md")


@pytest.mark.parametrize("name, obj", [
    ("AbsorbingLayer", ss.AbsorbingLayer.__init__),
    ("Simulation.run", ss.Simulation.run),
    ("ss.Gauges", ss.Gauges.__init__),
    ("ss.sweep", ss.sweep),
])
def test_the_user_guide_gives_the_signatures_as_they_are(name, obj):
    import ast
    import inspect
    import re

    with open(GUIDE, encoding="utf-8") as f:
        text = f.read()
    # The signature: the mention with defaults (not `AbsorbingLayer(...)` in prose).
    found = [m for m in re.findall(r"`" + re.escape(name) + r"\((.*?)\)`", text, flags=re.S)
             if "=" in m]
    assert found, f"{name}(...) is not in the guide"
    documented = []
    for part in " ".join(found[0].split()).split(", "):
        key, _, default = part.partition("=")
        documented.append((key, ast.literal_eval(default) if default else inspect.Parameter.empty))
    actual = []
    for p in inspect.signature(obj).parameters.values():
        if p.name == "self":
            continue
        if p.kind is p.KEYWORD_ONLY and ("*", inspect.Parameter.empty) not in actual:
            actual.append(("*", inspect.Parameter.empty))
        actual.append((p.name, p.default))
    assert documented == actual


# -- memory limits, step sequence -------------------------------------------------------------
def test_the_memory_refusal_reads_container_and_ulimit_limits(tmp_path):
    from shallowsph import scene as scene_module

    (tmp_path / "memory.max").write_text("123456789\n")
    assert scene_module._cgroup_limit(str(tmp_path)) == 123456789
    (tmp_path / "memory.max").write_text("max\n")
    assert scene_module._cgroup_limit(str(tmp_path)) is None  # "max": no limit
    script = textwrap.dedent("""
        import resource
        import shallowsph as ss
        resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, resource.getrlimit(resource.RLIMIT_AS)[1]))
        try:
            ss.Scene(lo=(0.0, 0.0), hi=(2100.0, 2100.0), dx=1.0)  # about 3.3 GiB
        except ValueError as exc:
            print(exc)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert "this process may use 3 GiB" in done.stdout, done.stdout + done.stderr


def test_gauges_recording_every_step_do_not_change_the_steps():
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.05, boundaries={"x+": ss.AbsorbingLayer(1.0)},
                     eta=ss.shape("gaussian", center=[5.0], width=1.0, amplitude=0.1))
    plain, gauged = ss.Simulation(scene), ss.Simulation(scene)
    plain.run(until=0.5)
    gauged.run(until=0.5, gauges=ss.Gauges([[2.0], [9.0]]))
    assert _same(plain, gauged)


def test_cli_checkpoint_restart_and_plot(tmp_path, capsys, monkeypatch):
    pytest.importorskip("matplotlib")
    scene = tmp_path / "a.toml"
    scene.write_text(SCENE)
    ckpt, out = tmp_path / "a.ckpt", tmp_path / "a.nc"
    assert main(["run", str(scene), "--until", "0.25", "--checkpoint", str(ckpt), "--out", "",
                 "--plot", "", "--no-progress"]) == 0
    assert ss.Simulation.load(ckpt).time == 0.25
    # Resumed on one thread: the same run (the count never changes the results).
    assert main(["run", str(scene), "--restart", str(ckpt), "--threads", "1", "--out", str(out),
                 "--plot", "", "--no-progress"]) == 0
    assert "resumed from" in capsys.readouterr().out
    straight = ss.scenefile.load(scene).make_simulation()
    straight.run(until=0.25)
    straight.run(until=0.5)
    with xr.open_dataset(out) as ds:
        assert ds["time"].values.tolist() == [0.25, 0.5]
        assert np.array_equal(ds["depth"].values[-1], straight.particles()["depth"])
    assert main(["plot", str(out)]) == 0
    assert (tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["plot", str(tmp_path / "none.nc")]) == 2
    assert main(["run", str(scene), "--restart", str(tmp_path / "none.ckpt")]) == 2
    assert "no checkpoint" in capsys.readouterr().err
    assert main(["run", str(scene), "--restart", str(ckpt), "--until", "0.1"]) == 2
    assert "after the end time" in capsys.readouterr().err

    def interrupt(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(ss.Simulation, "run", interrupt)
    assert main(["run", str(scene), "--checkpoint", str(tmp_path / "b.ckpt"), "--out", "",
                 "--plot", ""]) == 130
    assert "--restart" in capsys.readouterr().out
    assert ss.Simulation.load(tmp_path / "b.ckpt").time == 0.0


def test_every_exception_class_is_documented_and_exported():
    with open(os.path.join(os.path.dirname(GUIDE), "errors.md"), encoding="utf-8") as f:
        text = f.read()
    for name in ss.errors.__all__:
        cls = getattr(ss.errors, name)
        assert issubclass(cls, ss.ShallowSphError) and getattr(ss, name) is cls
        assert f"`shallowsph.{name}`" in text or name == "ShallowSphError", name


def test_the_guides_process_snippets_are_guarded():
    """Pasted into a script, a cluster or process pool outside ``if __name__ ==
    "__main__":`` is started again by each worker that imports the script."""
    import re

    with open(GUIDE, encoding="utf-8") as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)
    starting = [b for b in blocks if re.search(r"LocalCluster\(|ProcessPoolExecutor\(", b)]
    assert starting
    for block in starting:
        guard = block.find('if __name__ == "__main__":')
        assert 0 <= guard < block.find("LocalCluster(" if "LocalCluster(" in block
                                       else "ProcessPoolExecutor("), block
