"""Comparisons with exact solutions: d'Alembert, Stoker, and 2D symmetry."""

import numpy as np
import pytest

import shallowsph as ss
from conftest import gaussian


@pytest.mark.parametrize("formulation", ["summation", "continuity"])
def test_linear_pulse_splits_as_dalembert(formulation):
    """Issue 2 acceptance: H = 1, a = 1e-3, w = 1 m, dx = 0.05, t = 4 s, defaults: <= 2 % of a."""
    a, w = 1e-3, 1.0
    f = lambda x: a * np.exp(-((x / w) ** 2))
    scene = ss.Scene(lo=(-20.0,), hi=(20.0,), dx=0.05, depth=1.0, eta=lambda p: f(p[:, 0]))
    options = {} if formulation == "summation" else dict(formulation="continuity", pressure="difference")
    sim = ss.Simulation(scene, **options)
    sim.run(until=4.0)
    p = sim.particles()
    eta, u = ss.analysis.dalembert(p["position"][:, 0], 4.0, f)
    # Second-order SPH with w/dx = 20 and the O(a/H) = 0.1 % nonlinearity: 2 % is the target.
    assert np.max(np.abs(p["depth"] - 1.0 - eta)) <= 0.02 * a
    assert np.max(np.abs(p["velocity"][:, 0] - u)) <= 0.02 * a * np.sqrt(9.81)
    # The halves travel at c = sqrt(g H): the right half's centroid sits at c t within one
    # spacing (nonlinearity moves it by 3a/(2H) c t = 0.02 m).
    x = p["position"][:, 0]
    bump = np.where(x > 0, p["depth"] - 1.0, 0.0) * p["volume"] / p["depth"]
    assert abs(np.sum(x * bump) / np.sum(bump) - np.sqrt(9.81) * 4.0) <= 0.05


@pytest.mark.parametrize("options, tolerance", [
    (dict(formulation="summation"), 0.01),
    (dict(formulation="continuity", pressure="difference"), 0.01),
    # The summed depth at a fixed h answers a displacement through the lattice's first kernel
    # moment M1, 1.0 % (h = 1.3 dx) to 1.2 % (1.5 dx) off 1 in 1D, and c^2 follows M1.
    (dict(formulation="summation", smoothing_length="fixed", pressure="difference"), 0.02),
])
@pytest.mark.parametrize("smoothing", [1.3, 1.5])
def test_standing_wave_oscillates_at_the_shallow_water_frequency(options, tolerance, smoothing):
    """A linear standing wave, lambda = 4 m = 80 dx, in a periodic box: omega = k sqrt(g H).

    The kernel's smoothing lowers omega by (k h)^2 times a moment of W, 2e-3 here; a = 1e-4 H
    keeps the nonlinearity at 1e-4 and leapfrog's phase error is (omega dt)^2 / 24 ~ 1e-5. The
    symmetric pressure forms without grad-h terms are left out: their stiffness rests on
    lattice sums of W'', 5-18 % off (documented under `pressure` in Simulation).
    """
    length, dx, a, g = 4.0, 0.05, 1e-4, 9.81
    k = 2 * np.pi / length
    scene = ss.Scene(lo=(0.0,), hi=(length,), dx=dx, depth=1.0,
                     eta=lambda p: a * np.cos(k * p[:, 0]),
                     boundaries={"x-": "periodic", "x+": "periodic"})
    sim = ss.Simulation(scene, viscosity="none", smoothing=smoothing, **options)
    times = np.linspace(0.0, 3.0, 151)
    amplitude = []
    for t in times:
        sim.run(until=t)
        p = sim.particles()
        amplitude.append(2 * np.mean((p["depth"] - 1.0) * np.cos(k * p["position"][:, 0])))
    amplitude = np.array(amplitude)
    i = np.nonzero(np.sign(amplitude[:-1]) != np.sign(amplitude[1:]))[0]
    zeros = times[i] - amplitude[i] * (times[i + 1] - times[i]) / (amplitude[i + 1] - amplitude[i])
    omega = np.pi / np.mean(np.diff(zeros))
    assert len(zeros) >= 4
    assert abs(omega / (k * np.sqrt(g)) - 1.0) <= tolerance


def test_stoker_dam_break():
    """Issue 2 acceptance: 1.0 m | 0.5 m, dx = 0.01, t = 1 s: mean |error| <= 1 % of h_left."""
    scene = ss.Scene(lo=(-5.0,), hi=(5.0,), dx=0.01, depth=0.5,
                     eta=lambda p: np.where(p[:, 0] < 0.0, 0.5, 0.0))
    sim = ss.Simulation(scene)
    sim.run(until=1.0)
    x = np.linspace(-4.9, 4.9, 4001)
    h, u = ss.analysis.stoker(x, 1.0, 1.0, 0.5)
    err = np.mean(np.abs(sim.depth_at(x[:, None]) - h))
    # The bore is smeared over a few h = 0.013 m and the fan's corners are rounded: the mean
    # error over 9.8 m is well below the 1 % target.
    assert err <= 0.01 * 1.0
    # Star state between fan and bore.
    h_star, u_star = ss.analysis.stoker_star_state(1.0, 0.5)
    mid = sim.depth_at([[1.5]])[0]
    assert abs(mid - h_star) <= 0.01 * h_star


def test_stoker_exact_solution_is_consistent():
    h_star, u_star = ss.analysis.stoker_star_state(10.0, 5.0)
    # Reference values for the 10 m | 5 m dam break of Vacondio et al. (2012), from Stoker's
    # solution: h* = 7.2692 m, u* = 2.920 m/s.
    assert abs(h_star - 7.2692) < 1e-3 and abs(u_star - 2.920) < 1e-3


@pytest.mark.parametrize("formulation", ["summation", "continuity"])
def test_radial_pulse_stays_symmetric_under_xy_swap(formulation):
    n, dx = 60, 0.1
    scene = ss.Scene(lo=(0.0, 0.0), hi=(n * dx, n * dx), dx=dx, depth=1.0,
                     eta=gaussian((3.0, 3.0), 0.6, 0.05))
    sim = ss.Simulation(scene, formulation=formulation)
    sim.run(until=1.0)
    p = sim.particles()
    depth = p["depth"].reshape(n, n)
    u = p["velocity"][:, 0].reshape(n, n)
    v = p["velocity"][:, 1].reshape(n, n)
    # Mirror particles see the same neighbours in a different summation order: round-off only.
    assert np.max(np.abs(depth - depth.T)) <= 1e-10
    assert np.max(np.abs(u - v.T)) <= 1e-10
    # And the pulse did move: the centre fell, a ring rose.
    assert depth[30, 30] < 1.0 + 0.05 * 0.5
