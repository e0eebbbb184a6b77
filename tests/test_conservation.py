"""Invariants under random smooth initial states, spacings and dimensions (hypothesis)."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

import shallowsph as ss
from conftest import gaussian

FORMULATIONS = [
    dict(),  # the default: the Riemann scheme with the blended pressure form
    dict(formulation="summation"),
    dict(formulation="summation", smoothing_length="fixed"),
    dict(formulation="continuity", pressure="symmetric"),
]
# The forms whose pair terms are all antisymmetric: momentum to round-off.
CONSERVATIVE = FORMULATIONS[1:] + [dict(pressure="symmetric")]


@st.composite
def smooth_scenes(draw, periodic=False, moving=False):
    """A random box, spacing and Gaussian hump (width >= 4 dx), 1D or 2D."""
    dim = draw(st.sampled_from([1, 2]))
    dx = draw(st.sampled_from([0.1, 0.2, 0.25]))
    n = draw(st.integers(20, 40) if dim == 2 else st.integers(40, 200))
    length = n * dx
    lo = tuple(draw(st.floats(-50, 50)) for _ in range(dim))
    hi = tuple(l + length for l in lo)
    center = tuple(l + draw(st.floats(0.3, 0.7)) * length for l in lo)
    width = draw(st.floats(4 * dx, 0.25 * length))
    amplitude = draw(st.floats(-0.2, 0.2))
    kind = "periodic" if periodic else "wall"
    sides = ["x-", "x+", "y-", "y+"][: 2 * dim]
    u0 = np.array([draw(st.floats(-0.5, 0.5)) for _ in range(dim)]) if moving else None
    velocity = None if u0 is None else (lambda p: np.broadcast_to(u0, p.shape))
    return ss.Scene(lo=lo, hi=hi, dx=dx, depth=1.0, eta=gaussian(center, width, amplitude),
                    velocity=velocity, boundaries={s: kind for s in sides})


@pytest.mark.parametrize("options", FORMULATIONS)
@given(scene=smooth_scenes())
def test_water_volume_is_conserved_exactly(options, scene):
    sim = ss.Simulation(scene, **options)
    v0 = sim.diagnostics()["volume"]
    sim.run(until=0.5)
    # Particles carry constant volumes: the total is the same sum of the same numbers.
    assert sim.diagnostics()["volume"] == v0


@pytest.mark.parametrize("options", CONSERVATIVE)
@given(scene=smooth_scenes(periodic=True, moving=True))
def test_momentum_is_conserved_in_periodic_boxes(options, scene):
    sim = ss.Simulation(scene, **options)
    d0 = sim.diagnostics()
    scale = np.sum(sim.particles()["volume"]) * 1.0  # sum m |v| with |v| ~ up to 0.5 + waves
    sim.run(until=0.5)
    drift = np.abs(sim.diagnostics()["momentum"] - d0["momentum"])
    # Forces are pairwise antisymmetric: only round-off (~1e-16 per pair and step) remains.
    assert np.all(drift <= 1e-10 * scale), drift / scale


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("options", FORMULATIONS)
@given(data=st.data())
def test_lake_at_rest_stays_at_rest(periodic, options, data):
    dim = data.draw(st.sampled_from([1, 2]))
    dx = data.draw(st.sampled_from([0.05, 0.1, 0.3]))
    depth = data.draw(st.floats(0.01, 10.0))
    n = 30 if dim == 1 else 14
    sides = ["x-", "x+", "y-", "y+"][: 2 * dim]
    scene = ss.Scene(lo=(0.0,) * dim, hi=(n * dx,) * dim, dx=dx, depth=depth,
                     boundaries={s: "periodic" if periodic else "wall" for s in sides})
    sim = ss.Simulation(scene, **options)
    sim.run(until=20 * dx / np.sqrt(9.81 * depth))
    p = sim.particles()
    c = np.sqrt(9.81 * depth)
    # A lattice with mirror images is exactly symmetric: forces cancel to round-off.
    assert np.max(np.abs(p["velocity"])) <= 1e-10 * c
    assert np.max(np.abs(p["depth"] - depth)) <= 1e-8 * depth


def _momentum_drift(dx, until):
    """Largest |total momentum - initial| / volume [m/s] over a run of a hump in a sheared
    flow on a periodic 8 m square, sampled every 0.25 s."""
    scene = ss.Scene(lo=(0.0, 0.0), hi=(8.0, 8.0), dx=dx, depth=1.0,
                     eta=gaussian((4.0, 4.0), 1.0, 0.05),
                     velocity=lambda p: np.column_stack([0.1 + 0.02 * np.sin(p[:, 1]),
                                                         np.full(len(p), 0.05)]),
                     boundaries={s: "periodic" for s in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene)
    m0, volume = sim.diagnostics()["momentum"], sim.diagnostics()["volume"]
    worst = 0.0
    for t in np.arange(0.25, until + 1e-9, 0.25):
        sim.run(until=t)
        worst = max(worst, np.max(np.abs(sim.diagnostics()["momentum"] - m0)) / volume)
    return worst


def test_the_default_momentum_drift_falls_with_dx():
    """The default's blended pressure form is conservative at bores only; in smooth flow its
    consistent part leaves a momentum drift of the size of the conservative form's geometric
    residual, first order in dx or better (measured 4x, 2.6x, 2x per halving from dx = 0.4
    to 0.05). Each halving must at least halve it, and it stays a small fraction of the
    mean flow (0.1 m/s)."""
    drifts = [_momentum_drift(dx, 2.0) for dx in (0.4, 0.2, 0.1)]
    assert drifts[1] <= 0.5 * drifts[0] and drifts[2] <= 0.5 * drifts[1], drifts
    assert drifts[0] <= 1e-5 * 0.1, drifts


def test_the_default_momentum_drift_stays_bounded_over_long_runs():
    """Over 20 s (30 crossings of the hump's waves) at dx = 0.2 the drift stays below
    1e-6 m/s, 1e-5 of the mean flow. It reaches 3e-8 in the first 2 s; growing linearly at
    that rate it would stay below the bound for 60 s, so what the bound catches is a drift
    that grows faster than linearly: an instability of the consistent part, not its
    consistency error (measured: 2.2e-7 at most to 20 s, 6e-7 to 60 s, fluctuating)."""
    assert _momentum_drift(0.2, 20.0) <= 1e-6


@given(scene=smooth_scenes(), shift=st.floats(-100.0, 100.0))
def test_translation_invariance(scene, shift):
    moved = ss.Scene(lo=tuple(l + shift for l in scene.lo), hi=tuple(h + shift for h in scene.hi),
                     dx=scene.dx, depth=1.0,
                     eta=lambda p: scene.eta(p - shift), boundaries=scene.boundaries)
    a, b = ss.Simulation(scene), ss.Simulation(moved)
    a.run(until=0.3)
    b.run(until=0.3)
    pa, pb = a.particles(), b.particles()
    # Positions differ by rounding of the shift (|x| ~ 100 m, eps ~ 1e-16): errors ~1e-13 m.
    assert np.allclose(pb["position"] - shift, pa["position"], rtol=0, atol=1e-9)
    assert np.allclose(pb["depth"], pa["depth"], rtol=0, atol=1e-9)


@given(scene=smooth_scenes(), seed=st.integers(0, 2**32 - 1))
def test_permutation_invariance(scene, seed):
    state = scene.initial_state()
    perm = np.random.default_rng(seed).permutation(len(state["position"]))
    shuffled = ss.Scene.from_particles(
        scene.lo, scene.hi, state["position"][perm], state["depth"][perm],
        velocity=state["velocity"][perm], area=state["area"][perm], boundaries=scene.boundaries)
    ordered = ss.Scene.from_particles(scene.lo, scene.hi, state["position"], state["depth"],
                                      area=state["area"], boundaries=scene.boundaries)
    a, b = ss.Simulation(ordered), ss.Simulation(shuffled)
    a.run(until=0.3)
    b.run(until=0.3)
    pa, pb = a.particles(), b.particles()
    # Only the order of floating-point sums changes: round-off, not physics.
    assert np.allclose(pb["depth"], pa["depth"][perm], rtol=0, atol=1e-11)
    assert np.allclose(pb["position"], pa["position"][perm], rtol=0, atol=1e-11)


@pytest.mark.parametrize("options", FORMULATIONS)
@pytest.mark.parametrize("dim", [1, 2])
def test_results_do_not_depend_on_thread_count(dim, options):
    lo, hi = (0.0,) * dim, (6.0,) * dim
    scene = ss.Scene(lo=lo, hi=hi, dx=0.1, eta=gaussian((2.5,) * dim, 0.8, 0.05))
    runs = []
    for threads in (1, 2, 2):
        sim = ss.Simulation(scene, threads=threads, **options)
        sim.run(until=0.5)
        runs.append(sim.particles())
    for other in runs[1:]:
        for key in runs[0]:
            assert np.array_equal(runs[0][key], other[key]), key
