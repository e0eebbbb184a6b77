"""Gauges, recorded runs (NetCDF through xarray), callbacks and progress bars."""

import io as stdio
import math

import numpy as np
import pytest

import shallowsph as ss
from shallowsph import progress

xr = pytest.importorskip("xarray")

G, H, A, W = 9.81, 1.0, 0.01, 1.0


def pulse_scene(layer=False, dx=0.1, length=40.0, center=20.0):
    boundaries = {"x+": ss.AbsorbingLayer(2.0)} if layer else None
    return ss.Scene(lo=(0.0,), hi=(length,), dx=dx, depth=H,
                    eta=ss.shape("gaussian", center=[center], width=W, amplitude=A),
                    boundaries=boundaries)


# -- gauges -------------------------------------------------------------------------------
def test_gauges_see_each_half_pulse_arrive_at_the_wave_speed():
    """A hump splits into two halves travelling at c = sqrt(g H): a gauge at distance d sees
    a peak of A/2 at t = d / c (d'Alembert)."""
    sim = ss.Simulation(pulse_scene())
    distances = np.array([5.0, 10.0])
    g = ss.Gauges(20.0 + distances[:, None], every=0.02)
    sim.run(until=4.0, gauges=g)
    assert g.t.shape == (201,) and g.eta.shape == (201, 2) and g.u.shape == (201, 2, 1)
    assert np.allclose(g.t, 0.02 * np.arange(201), rtol=0, atol=1e-12)
    c = math.sqrt(G * H)
    peak_t = g.t[np.argmax(g.eta, axis=0)]
    assert np.allclose(peak_t, distances / c, rtol=0.03)
    assert np.allclose(g.eta.max(axis=0), A / 2, rtol=0.08)
    # A right-going wave: u = c eta / H at the gauge.
    k = np.argmax(g.eta[:, 1])
    assert g.u[k, 1, 0] == pytest.approx(c * g.eta[k, 1] / H, rel=0.05)


def test_gauges_start_from_the_initial_state():
    scene = pulse_scene()
    sim = ss.Simulation(scene)
    g = ss.Gauges([20.0, 30.0], every=0.5)  # a 1-D list: points of a 1D scene
    sim.run(until=1.0, gauges=g)
    assert g.t.tolist() == [0.0, 0.5, 1.0]
    # SPH interpolation smooths the crest by under 1 %.
    assert g.eta[0] == pytest.approx([A, 0.0], rel=0.01, abs=1e-9)
    assert np.all(g.u[0] == 0.0)
    assert np.allclose(g.eta + g.still_depth, g.depth)


def test_gauges_every_step_keep_the_step_sequence():
    scene = pulse_scene(layer=True)
    plain = ss.Simulation(scene)
    plain.run(until=2.0)
    recorded = ss.Simulation(scene)
    g = ss.Gauges([[10.0], [39.0]])
    recorded.run(until=2.0, gauges=g)
    assert recorded.steps == plain.steps and recorded.time == 2.0
    assert len(g.t) == recorded.steps + 1 and np.all(np.diff(g.t) > 0)
    a, b = plain.particles(), recorded.particles()
    assert np.allclose(a["depth"], b["depth"], rtol=0, atol=1e-12)
    # Recording goes on across runs without repeating a time.
    recorded.run(until=2.5, gauges=g)
    assert len(g.t) == recorded.steps + 1 and g.t[-1] == 2.5


def test_bad_gauges_are_refused():
    sim = ss.Simulation(pulse_scene(layer=True))
    with pytest.raises(ValueError, match="gauge 'far' at \\[41.0\\] lies outside the physical"):
        sim.run(until=0.1, gauges=ss.Gauges([[10.0], [41.0]], names=["near", "far"]))
    inside_layer = ss.Gauges([[41.0]], include_layers=True)
    sim.run(until=0.1, gauges=inside_layer)
    assert np.isfinite(inside_layer.eta).all()
    with pytest.raises(ValueError, match="2D but the scene is 1D"):
        sim.run(until=0.2, gauges=ss.Gauges([[1.0, 2.0]]))
    with pytest.raises(ValueError, match="another Simulation"):
        ss.Simulation(pulse_scene()).run(until=0.1, gauges=inside_layer)
    with pytest.raises(ValueError, match="every"):
        ss.Gauges([[1.0]], every=0.0)
    with pytest.raises(ValueError, match="names"):
        ss.Gauges([[1.0], [2.0]], names=["a"])


# -- callbacks and snapshots ----------------------------------------------------------------
def test_callback_runs_at_each_snapshot_time():
    sim = ss.Simulation(pulse_scene())
    seen = []
    sim.run(until=1.0, every=0.3, callback=lambda s: seen.append((s.time, s.diagnostics()["volume"])))
    times = [t for t, _ in seen]
    assert times == pytest.approx([0.0, 0.3, 0.6, 0.9, 1.0], abs=1e-12)
    assert times[-1] == 1.0 and sim.time == 1.0
    volumes = np.array([v for _, v in seen])
    assert np.allclose(volumes, volumes[0], rtol=1e-12)  # walls keep the water
    seen.clear()
    sim.run(until=1.5, callback=lambda s: seen.append((s.time, None)))
    assert [t for t, _ in seen] == [1.0, 1.5]


# -- NetCDF output ------------------------------------------------------------------------
def test_run_file_holds_snapshots_gauges_and_the_scene(tmp_path):
    scene = pulse_scene(layer=True)
    sim = ss.Simulation(scene)
    g = ss.Gauges([[25.0], [30.0]], every=0.1, names=["a", "b"])
    path = tmp_path / "run.nc"
    sim.run(until=1.0, every=0.5, output=path, gauges=g)
    with xr.open_dataset(path) as ds:
        assert ds.attrs["Conventions"].startswith("CF-")
        assert ds.sizes["time"] == 3 and ds.sizes["particle"] == len(sim)
        assert ds["time"].values.tolist() == [0.0, 0.5, 1.0]
        # Simulated seconds, not a date: no CF `standard_name: time` (issue 14).
        assert ds["time"].attrs["units"] == "s" and "standard_name" not in ds["time"].attrs
        assert ds.attrs["status"] == "complete"
        for name, units in (("x", "m"), ("u", "m s-1"), ("depth", "m"), ("eta", "m"),
                            ("gauge_eta", "m"), ("gauge_u", "m s-1"), ("gauge_x", "m")):
            assert ds[name].attrs["units"] == units
            assert ds[name].attrs.get("long_name")
        assert ds["u"].attrs["standard_name"] == "barotropic_sea_water_x_velocity"
        # The last snapshot is the simulation's state; the first the scene's initial state.
        p = sim.particles()
        assert np.array_equal(ds["x"].values[-1], p["position"][:, 0])
        assert np.array_equal(ds["depth"].values[-1], p["depth"])
        state = scene.initial_state()
        assert np.array_equal(ds["depth"].values[0], state["depth"])
        assert ds["eta"].values[0].max() == pytest.approx(A, rel=5e-3)
        assert np.array_equal(ds["in_layer"].values[-1].astype(bool), p["in_layer"])
        # Domain totals close the water budget.
        budget = ds["total_volume"] - (ds["total_volume"][0] + ds["volume_exchanged"])
        assert np.allclose(budget, 0.0, atol=1e-12 * float(ds["total_volume"][0]))
        # Gauge series as recorded.
        assert np.array_equal(ds["gauge_eta"].values, g.eta)
        assert ds["gauge"].values.tolist() == ["a", "b"]
        # The scene is stored as a scene file and rebuilds the run.
        assert ds.attrs["scene_format"] == "toml"
        again = ss.io.scene_file(ds)
        assert again.make_simulation().options == sim.options
        rebuilt = again.scene.initial_state()
        assert all(np.array_equal(rebuilt[k], state[k]) for k in state)
        assert np.allclose(ds.attrs["box_hi"], scene.box_hi)


def test_run_file_of_a_2d_float32_lambda_scene(tmp_path):
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3.0, 2.0), dx=0.2,
                     eta=lambda p: 0.01 * np.exp(-((p[:, 0] - 1.5) ** 2 + (p[:, 1] - 1.0) ** 2)))
    sim = ss.Simulation(scene, precision="float32")
    path = tmp_path / "run2d.nc"
    sim.run(until=0.2, output=path, gauges=ss.Gauges([[1.5, 1.0]]))
    with xr.open_dataset(path) as ds:
        assert {"x", "y"} <= set(ds.coords) and {"u", "v", "gauge_v"} <= set(ds.data_vars)
        assert ds["depth"].dtype == np.float32
        assert ds["time"].values.tolist() == [0.0, 0.2]
        assert ds.attrs["scene_format"] == "repr" and "Scene(" in ds.attrs["scene"]
        with pytest.raises(ValueError, match="repr"):
            ss.io.scene_file(ds)


def test_an_interrupted_run_keeps_what_it_recorded(tmp_path):
    sim = ss.Simulation(pulse_scene())
    path = tmp_path / "partial.nc"

    def stop(s):
        if s.time >= 0.5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sim.run(until=2.0, every=0.25, output=path, callback=stop)
    with xr.open_dataset(path) as ds:
        assert ds["time"].values.tolist() == [0.0, 0.25, 0.5]


def test_bad_run_arguments():
    sim = ss.Simulation(pulse_scene())
    with pytest.raises(ValueError, match="every"):
        sim.run(until=1.0, every=-1.0)
    with pytest.raises(TypeError, match="callback"):
        sim.run(until=1.0, callback=3)
    with pytest.raises(TypeError, match="gauges"):
        sim.run(until=1.0, gauges=[[1.0]])
    assert sim.time == 0.0


# -- progress -----------------------------------------------------------------------------
class FakeTerminal(stdio.StringIO):
    def isatty(self):
        return True


def test_progress_is_off_in_ci_and_off_the_terminal(monkeypatch):
    monkeypatch.delenv("SHALLOWSPH_PROGRESS", raising=False)
    monkeypatch.setenv("CI", "true")
    assert not progress.enabled(None, FakeTerminal())
    monkeypatch.delenv("CI")
    assert progress.enabled(None, FakeTerminal())
    assert not progress.enabled(None, stdio.StringIO())
    assert not progress.enabled(False, FakeTerminal())
    assert progress.enabled(True, stdio.StringIO())
    monkeypatch.setenv("SHALLOWSPH_PROGRESS", "0")
    assert not progress.enabled(None, FakeTerminal())


def test_a_terminal_gets_a_bar_with_time_and_steps_per_second(monkeypatch):
    pytest.importorskip("tqdm")
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("SHALLOWSPH_PROGRESS", raising=False)
    monkeypatch.setattr(progress, "DELAY", 0.0)
    monkeypatch.setattr(progress, "MININTERVAL", 0.0)
    monkeypatch.setattr(progress, "AUTO_MIN_WORK", 0.0)
    terminal = FakeTerminal()
    monkeypatch.setattr("sys.stderr", terminal)
    scene = pulse_scene()
    plain = ss.Simulation(scene)
    plain.run(until=1.0, progress=False)
    sim = ss.Simulation(scene)
    sim.run(until=1.0)
    text = terminal.getvalue()
    assert "steps/s" in text and "t = " in text and "%|" in text
    # The bar follows the core's own steps: the run is the same.
    assert sim.steps == plain.steps
    assert np.allclose(sim.particles()["depth"], plain.particles()["depth"], rtol=0, atol=1e-12)


def test_short_runs_in_a_terminal_run_in_one_call(monkeypatch):
    """A run too short to need a bar is the plain run, bit for bit."""
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("SHALLOWSPH_PROGRESS", raising=False)
    monkeypatch.setattr(progress, "DELAY", 0.0)
    terminal = FakeTerminal()
    monkeypatch.setattr("sys.stderr", terminal)
    scene = pulse_scene()
    plain, auto = ss.Simulation(scene), ss.Simulation(scene)
    plain.run(until=1.0, progress=False)
    auto.run(until=1.0)
    assert terminal.getvalue() == ""
    assert np.array_equal(plain.particles()["depth"], auto.particles()["depth"])


def test_no_bar_in_ci_even_on_a_terminal(monkeypatch):
    monkeypatch.setenv("CI", "true")
    monkeypatch.setattr(progress, "DELAY", 0.0)
    monkeypatch.setattr(progress, "AUTO_MIN_WORK", 0.0)
    terminal = FakeTerminal()
    monkeypatch.setattr("sys.stderr", terminal)
    ss.Simulation(pulse_scene()).run(until=0.5)
    assert terminal.getvalue() == ""


def test_figures_draw_run_files(tmp_path):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    sim = ss.Simulation(pulse_scene(layer=True))
    path = tmp_path / "run.nc"
    sim.run(until=1.0, every=0.25, output=path, gauges=ss.Gauges([[25.0], [30.0]], every=0.1))
    ax = ss.plot.profiles(path)
    assert len(ax.lines) == 5  # one profile per snapshot
    assert [t.get_text() for t in ax.texts][-1] == "t = 1 s"
    with xr.open_dataset(path) as ds:
        ax = ss.plot.gauge_series(ds, variable="u")
        assert len(ax.lines) == 2
        assert np.array_equal(ax.lines[0].get_ydata(), ds["gauge_u"].values[:, 0])
        with pytest.raises(ValueError, match="2D"):
            ss.plot.surface(ds)
    ss.plot.save(ax, tmp_path / "g.png")
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
