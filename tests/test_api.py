"""The public contract of the core-engine issue: names, shapes, units and errors."""

import numpy as np
import pytest

import shallowsph as ss


def test_contract_example_runs_in_1d():
    scene = ss.Scene(
        lo=(0.0,), hi=(100.0,), dx=0.1, depth=1.0,
        eta=lambda p: 0.1 * np.exp(-((p[:, 0] - 75.0) / 3.0) ** 2),
        velocity=None,
        boundaries={"x-": "wall", "x+": "wall"},
        gravity=9.81,
    )
    sim = ss.Simulation(scene, kernel="wendland_c2", smoothing=1.3, threads=None)
    sim.run(until=2.0)
    assert sim.time == 2.0
    assert sim.steps > 0
    p = sim.particles()
    n = scene.n_particles
    assert p["position"].shape == (n, 1) and p["velocity"].shape == (n, 1)
    assert p["depth"].shape == (n,) and p["volume"].shape == (n,)
    d = sim.depth_at(np.array([[50.0], [60.0]]))
    assert d.shape == (2,)
    # Far from the hump the water is still: depth is H to the calibration tolerance.
    assert np.allclose(d, 1.0, atol=1e-6)
    diag = sim.diagnostics()
    assert set(diag) >= {"volume", "momentum", "energy"}
    assert diag["momentum"].shape == (1,)
    assert diag["energy"] > 0


def test_contract_example_runs_in_2d():
    scene = ss.Scene(lo=(0, 0), hi=(4.0, 3.0), dx=0.1, depth=1.0,
                     eta=lambda p: 0.01 * np.exp(-((p[:, 0] - 2) ** 2 + (p[:, 1] - 1.5) ** 2)),
                     boundaries={"x-": "wall", "x+": "wall", "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    sim.run(until=0.3)
    p = sim.particles()
    assert p["position"].shape == (1200, 2)
    assert sim.diagnostics()["momentum"].shape == (2,)
    assert sim.depth_at([[2.0, 1.5], [100.0, 100.0]]).shape == (2,)
    assert np.isnan(sim.depth_at([[100.0, 100.0]]))[0]


def test_run_lands_exactly_and_can_continue(pulse_1d):
    sim = ss.Simulation(pulse_1d)
    for t in (0.1, 0.1, 0.37, 1.0):
        sim.run(until=t)
        assert sim.time == t
    with pytest.raises(ValueError, match="until"):
        sim.run(until=0.5)
    with pytest.raises(ValueError, match="until"):
        sim.run(until=float("nan"))


def test_particles_come_back_in_lattice_order(pulse_1d):
    sim = ss.Simulation(pulse_1d)
    x = sim.particles()["position"][:, 0]
    assert np.array_equal(x, pulse_1d.lattice()[:, 0])
    assert np.all(np.diff(x) > 0)


def test_float32_returns_float32_arrays(pulse_1d):
    sim = ss.Simulation(pulse_1d, precision="float32")
    sim.run(until=0.2)
    p = sim.particles()
    assert p["depth"].dtype == np.float32 and p["position"].dtype == np.float32


@pytest.mark.parametrize(
    "kwargs, error, word",
    [
        (dict(dx=0.0), ValueError, "dx"),
        (dict(dx=float("nan")), ValueError, "dx"),
        (dict(dx="0.1"), TypeError, "dx"),
        (dict(lo=(1.0,), hi=(0.0,)), ValueError, "lo < hi"),
        (dict(lo=(0.0, 0.0), hi=(1.0,)), ValueError, "same length"),
        (dict(lo=(0.0,) * 3, hi=(1.0,) * 3), ValueError, "1 or 2"),
        (dict(depth=-1.0), ValueError, "depth"),
        (dict(gravity=0.0), ValueError, "gravity"),
        (dict(boundaries={"z-": "wall"}), ValueError, "z-"),
        (dict(boundaries={"x-": "sponge"}), ValueError, "x-"),
        (dict(boundaries={"x-": "periodic"}), ValueError, "periodic"),
    ],
)
def test_bad_scene_arguments_are_named(kwargs, error, word):
    args = dict(lo=(0.0,), hi=(10.0,), dx=0.1)
    args.update(kwargs)
    with pytest.raises(error, match=word):
        ss.Scene(**args)


@pytest.mark.parametrize(
    "eta, word",
    [
        (lambda p: np.zeros(3), "eta"),
        (lambda p: np.full(len(p), np.nan), "eta"),
        (lambda p: np.full(len(p), -2.0), "depth"),
    ],
)
def test_bad_initial_conditions_are_refused(eta, word):
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, eta=eta)
    with pytest.raises(ValueError, match=word):
        ss.Simulation(scene)


@pytest.mark.parametrize(
    "kwargs, error, word",
    [
        (dict(kernel="gauss"), ValueError, "kernel"),
        (dict(smoothing=0.1), ValueError, "smoothing"),
        (dict(cfl=0.0), ValueError, "cfl"),
        (dict(cfl=2.0), ValueError, "cfl"),
        (dict(threads=0), ValueError, "threads"),
        (dict(threads=1.5), TypeError, "threads"),
        (dict(formulation="sph"), ValueError, "formulation"),
        (dict(viscosity="strong"), ValueError, "viscosity"),
        (dict(precision="float16"), ValueError, "precision"),
    ],
)
def test_bad_simulation_options_are_named(pulse_1d, kwargs, error, word):
    with pytest.raises(error, match=word):
        ss.Simulation(pulse_1d, **kwargs)


def test_query_points_of_wrong_dimension(pulse_1d):
    sim = ss.Simulation(pulse_1d)
    with pytest.raises(ValueError, match="points"):
        sim.depth_at(np.zeros((3, 2)))


def test_exceptions_form_one_tree():
    assert issubclass(ss.SimulationDiverged, ss.ShallowSphError)
    assert issubclass(ss.ShallowSphError, Exception)
