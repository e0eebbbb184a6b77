"""The scheme issue (11): the cases the first engine could not see, as tests.

The ones the default scheme still fails are marked ``xfail(strict=True)`` with the measured
failure in the reason: they run every time, and the day the scheme passes them they fail as
XPASS, so the mark has to go with the fix (docs/scheme.md has the numbers).
"""

import math

import numpy as np
import pytest

import shallowsph as ss

G = 9.81


def test_radial_reference_converges_at_second_order():
    """The finite-volume reference of the 2D cases is itself checked: its error falls about
    4x per halving of dr (MUSCL-HLL, SSP-RK2) and conserves volume in the cylinder."""
    hump = lambda r: 1.0 + 0.01 * np.exp(-(r**2))
    results = {dr: ss.analysis.radial_shallow_water(hump, until=1.5, r_max=8.0, dr=dr)
               for dr in (0.02, 0.01, 0.005)}
    r_fine, h_fine, _ = results[0.005]
    errors = [np.max(np.abs(results[dr][1] - np.interp(results[dr][0], r_fine, h_fine)))
              for dr in (0.02, 0.01)]
    assert errors[0] / errors[1] > 3.0, errors
    # Volume: sum of h times the annulus areas, before and after (walls at 0 and r_max).
    r, h, _ = results[0.01]
    area = math.pi * ((r + 0.005) ** 2 - (r - 0.005) ** 2)
    assert abs(np.sum(h * area) - np.sum(hump(r) * area)) <= 1e-12 * np.sum(h * area)


def _radial_error(dx, until=2.5, **options):
    scene = ss.Scene(lo=(0.0, 0.0), hi=(20.0, 20.0), dx=dx, depth=1.0,
                     eta=lambda p: 0.01 * np.exp(-((p[:, 0] - 10) ** 2 + (p[:, 1] - 10) ** 2)))
    sim = ss.Simulation(scene, **options)
    sim.run(until=until)
    r, h, _ = ss.analysis.radial_shallow_water(lambda r: 1.0 + 0.01 * np.exp(-(r**2)),
                                               until=until, r_max=10.0, dr=0.005)
    peak = np.max(h[r > 2.0]) - 1.0
    s = np.linspace(0.0, 9.5, 191)
    error = 0.0
    for angle in (0.0, 0.5 * math.pi, 0.25 * math.pi, 0.75 * math.pi):
        points = np.column_stack([10 + s * math.cos(angle), 10 + s * math.sin(angle)])
        error = max(error, np.nanmax(np.abs(sim.depth_at(points) - np.interp(s, r, h))))
    return error / peak


@pytest.fixture(scope="module")
def radial_errors():
    return _radial_error(0.2), _radial_error(0.1)


@pytest.mark.slow
def test_2d_radial_gaussian_converges_to_the_reference(radial_errors):
    """The error falls at least 1.8x per halving of dx (second order would be 4x; the
    kernel's smoothing error is O(h^2)), and at dx = 0.1 it is below 5 % of the peak."""
    coarse, fine = radial_errors
    assert coarse / fine >= 1.8
    assert fine <= 0.05


@pytest.mark.slow
def test_2d_radial_gaussian_meets_the_issue_target(radial_errors):
    """Issue 11 target: at dx = 0.1 at most 2 % of the wave peak (0.97 % since finding 9;
    2.05 % with finding 8's ungated damping, which the blended pressure made unnecessary)."""
    assert radial_errors[1] <= 0.02


def _stoker_error(dx):
    scene = ss.Scene(lo=(-10.0,), hi=(10.0,), dx=dx,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5))
    sim = ss.Simulation(scene)
    sim.run(until=1.0)
    p = sim.particles()
    x = p["position"][:, 0]
    h, _ = ss.analysis.stoker(x, 1.0, 1.0, 0.5)
    disturbed = np.abs(x) < math.sqrt(G) + 1.0
    return float(np.mean(np.abs(p["depth"][disturbed] - h[disturbed])))


def test_stoker_dam_break_converges_and_meets_the_issue_target():
    """Issue 11: 1.0 | 0.5 m, t = 1 s, the mean depth error over the disturbed region is at
    most 0.12 % of h_left at dx = 0.01 and falls at order >= 0.8 (a bore's error is first
    order; the fan's is second). This is what a neighbour search that changed which pairs the
    force pass's blend weight sees showed first (0.143 %, order 0.6): the blend looks as far
    as the largest support, `Sums::each_candidate`."""
    coarse, fine = _stoker_error(0.02), _stoker_error(0.01)
    assert fine <= 0.0012 * 1.0, fine
    assert coarse / fine >= 2**0.8, (coarse, fine)


def test_2d_circular_dam_break_converges_at_first_order():
    """The 2D case: a circular dam break (1.0 m within r = 2.5 m, 0.5 m outside, t = 1 s,
    bench/cost_accuracy.py's case) against the radial reference: the L1 error over r < 9 m,
    dominated by the bore, falls at order >= 0.8 from dx = 0.2 to 0.1."""
    r_ref, h_ref, _ = ss.analysis.radial_shallow_water(
        lambda r: np.where(r < 2.5, 1.0, 0.5), until=1.0, r_max=12.0, dr=5e-3)
    g = np.arange(1.0, 19.0 + 1e-9, 0.1)
    pts = np.column_stack([a.ravel() for a in np.meshgrid(g, g)])
    radius = np.hypot(pts[:, 0] - 10.0, pts[:, 1] - 10.0)
    pts, radius = pts[radius < 9.0], radius[radius < 9.0]
    errors = []
    for dx in (0.2, 0.1):
        scene = ss.Scene(lo=(0.0, 0.0), hi=(20.0, 20.0), dx=dx, depth=0.5,
                         eta=lambda p: np.where(np.hypot(p[:, 0] - 10, p[:, 1] - 10) < 2.5,
                                                0.5, 0.0))
        sim = ss.Simulation(scene)
        sim.run(until=1.0)
        errors.append(np.mean(np.abs(sim.depth_at(pts) - np.interp(radius, r_ref, h_ref))))
    assert errors[0] / errors[1] >= 2**0.8, errors
    assert errors[1] <= 0.02 * 0.5, errors  # a bore smeared over a few h: well under 2 % of the jump


def test_a_planar_dam_break_stays_planar_in_2d():
    """A 1.0 | 0.5 m dam break across a 2D channel, periodic across it: the exact solution
    has no transverse velocity, and the scheme's only source of one is round-off (1e-16
    relative). With the gauge pressure P - P0 > 0 behind the bore the old default let the
    lattice's grid-scale mode grow from 1e-12 to 2e-4 m/s between 1 and 2.5 s (finding 8 of
    docs/scheme.md); any growth at that rate shows by 2.5 s, so max |v_y| <= 1e-9 m/s."""
    scene = ss.Scene(lo=(-10.0, 0.0), hi=(10.0, 0.6), dx=0.05,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5),
                     boundaries={"y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    sim.run(until=2.5)
    p = sim.particles()
    assert np.max(np.abs(p["velocity"][:, 1])) <= 1e-9
    # And it is the dam break: the middle state within the bore-capturing error.
    h_star, u_star = ss.analysis.stoker_star_state(1.0, 0.5)
    middle = np.abs(p["position"][:, 0] - 2.0) < 1.0
    assert np.max(np.abs(p["depth"][middle] - h_star)) <= 0.01 * h_star


@pytest.mark.slow
def test_2d_still_water_with_a_tiny_bump_stays_at_linear_amplitude():
    """A 1e-6 m bump in a 20 m walled basin, for 60 s (about 40 crossings of the bump's
    waves): linear theory moves the water by about c a / H = 3e-6 m/s, and nothing may grow:
    max |v| within 3e-5 m/s, the wave energy never above its initial value plus 1 %, the
    total energy never above its initial value beyond round-off. (The old default's currents
    reached 0.16 m/s within 10 s: the square lattice relaxed.) Run on the quarter x, y >= 10 m
    with walls on the symmetry lines: a wall is a mirror here (its particles' images), and
    the quarter's lattice is the basin's, so it is the basin's symmetric solution at a
    quarter of the cost."""
    bump = lambda p: 1e-6 * np.exp(-((p[:, 0] - 10.0) ** 2 + (p[:, 1] - 10.0) ** 2))
    scene = ss.Scene(lo=(10.0, 10.0), hi=(20.0, 20.0), dx=0.2, depth=1.0, eta=bump)
    sim = ss.Simulation(scene)
    start = sim.diagnostics()
    for t in np.arange(4.0, 60.0 + 1e-9, 4.0):
        sim.run(until=float(t))
        d = sim.diagnostics()
        assert np.max(np.linalg.norm(sim.particles()["velocity"], axis=1)) <= 3e-5, t
        assert d["wave_energy"] <= 1.01 * start["wave_energy"], t
        assert d["energy"] <= start["energy"] * (1 + 1e-12), t


def test_a_bore_leaves_through_absorbing_layers_1d():
    """A 1.0 | 0.5 m dam break with 2 m layers on both ends: once both waves have left, the
    domain holds Stoker's middle state (h* = 0.727 m, u* = 0.92 m/s) within 1 %. (The old
    layered default diverged at 0.11 s. The left layer's outer edge is a wall, so the current
    u* draws its particles into the domain: before the layers refilled by splitting
    (``layer_split_spacing``) the default stopped at 6.0 s with LayerEmptied, and unguarded
    it went on finite and wrong, u* off by 2.2 % at 8 s and 73 % at 40 s.)"""
    scene = ss.Scene(lo=(-10.0,), hi=(10.0,), dx=0.02,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5),
                     boundaries={"x-": ss.AbsorbingLayer(width=2.0),
                                 "x+": ss.AbsorbingLayer(width=2.0)})
    sim = ss.Simulation(scene)
    # The bore leaves the 10 m half at 4.5 m/s (t = 2.2 s), the rarefaction's tail moves
    # left at u* - sqrt(g h*) = -1.75 m/s (gone at t = 5.7 s): by 8 s only h*, u* is left.
    sim.run(until=8.0)
    h_star, u_star = ss.analysis.stoker_star_state(1.0, 0.5)
    p = sim.particles()
    inside = ~p["in_layer"]
    assert np.max(np.abs(p["depth"][inside] - h_star)) <= 0.01 * h_star
    assert np.max(np.abs(p["velocity"][inside, 0] - u_star)) <= 0.01 * u_star


def test_a_1d_lake_above_the_background_depth_stays_at_rest_for_long():
    """A periodic 1D lake 0.727 m deep with the background depth 0.5 m (the middle state of
    a 1.0 | 0.5 dam break): at rest, a 1e-9 m/s perturbation may only stay or decay, over
    40 s (about 200 crossings of the 4 m box). Before finding 9 the force read kernel
    corrections of the previous depths, and every wave grew (1.8e-9 -> 4e-4 m/s in 40 s)."""
    rng = np.random.default_rng(1)
    scene = ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.05, depth=0.727,
                     velocity=lambda p: 1e-9 * rng.standard_normal((len(p), 1)),
                     boundaries={"x-": "periodic", "x+": "periodic"})
    sim = ss.Simulation(scene, background_depth=0.5)
    start = np.max(np.abs(sim.particles()["velocity"]))
    sim.run(until=40.0)
    assert np.max(np.abs(sim.particles()["velocity"])) <= 2.0 * start


def test_a_2d_lake_above_the_background_depth_stays_at_rest_for_long():
    """The same lake in 2D (periodic 1.6 m square, dx = 0.05), for 20 s: the square lattice
    under the symmetric form's gauge pressure buckles (a static instability, rows sliding
    against each other: the linearised scheme has a real eigenvalue of 6.9 /s; damping only
    slows it, 1e-9 -> 1.3e-6 m/s in 20 s with finding 8's), which the blended pressure form
    removes: the perturbation may only stay or decay (docs/scheme.md, finding 9)."""
    rng = np.random.default_rng(2)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(1.6, 1.6), dx=0.05, depth=0.727,
                     velocity=lambda p: 1e-9 * rng.standard_normal((len(p), 2)),
                     boundaries={s: "periodic" for s in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene, background_depth=0.5)
    start = np.max(np.abs(sim.particles()["velocity"]))
    sim.run(until=20.0)
    assert np.max(np.abs(sim.particles()["velocity"])) <= 2.0 * start


def _lake_at_rest(position, length, area, until, rng, **options):
    """A periodic lake 0.727 m deep over the background depth 0.5 m (a bore's middle state)
    on the particles at ``position`` (shape (N, dim), in a box ``length`` wide), each of
    ``area``, with a 1e-9 m/s random velocity from ``rng``: max |v| at the start and at
    ``until``."""
    dim = position.shape[1]
    sides = ("x-", "x+", "y-", "y+")[: 2 * dim]
    scene = ss.Scene.from_particles((0.0,) * dim, (length,) * dim, position,
                                    depth=np.full(len(position), 0.727),
                                    velocity=1e-9 * rng.standard_normal(position.shape),
                                    area=area, boundaries={s: "periodic" for s in sides})
    sim = ss.Simulation(scene, background_depth=0.5, **options)
    start = np.max(np.abs(sim.particles()["velocity"]))
    sim.run(until=until)
    return start, np.max(np.abs(sim.particles()["velocity"]))


def _jittered_lake(dim, n, dx, jitter, until, seed=3, **options):
    """That lake on n^dim particles moved off their lattice by up to ``jitter`` dx per axis,
    with equal areas dx^dim (``options`` for the Simulation)."""
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(*[np.arange(n)] * dim, indexing="ij"), -1).reshape(-1, dim)
    position = (grid + 0.5 + rng.uniform(-jitter, jitter, grid.shape)) * dx
    return _lake_at_rest(position, n * dx, dx**dim, until, rng, **options)


@pytest.mark.slow
@pytest.mark.parametrize("jitter", [0.1, 0.3])
def test_a_2d_lake_on_a_jittered_arrangement_stays_at_rest_for_long(jitter):
    """Issue 11: still water stays still on any arrangement a run produces. A 2D lake on a
    lattice jittered by 0.1 and 0.3 dx (32 x 32 particles, dx = 0.05), for 60 s (about 100
    crossings of the 1.6 m box): the perturbation may only stay or decay. Before the adjoint
    coupling (docs/scheme.md, finding 12) it grew to 1.1e-5 m/s in 20 s at 0.1 dx, and at
    0.3 dx to 0.13 m/s in 2 s, then diverged; with it both decay (to about 2e-10 m/s at 60 s)."""
    start, end = _jittered_lake(2, 32, 0.05, jitter, 60.0)
    assert end <= 2.0 * start


def test_a_1d_lake_on_a_jittered_arrangement_stays_at_rest_for_long():
    """The same lake in 1D: 200 particles at dx = 0.02 jittered by 0.1 dx, for 40 s (about
    2e4 steps, 60 crossings of the 4 m box): the perturbation may only stay or decay. With the
    adjoint coupling alone it grew from 3e-9 to 1-2e-3 m/s (9.2e-3 before it); particle
    shifting (docs/scheme.md, finding 13) relaxes the jitter and it decays."""
    start, end = _jittered_lake(1, 200, 0.02, 0.1, 40.0)
    assert end <= 2.0 * start


def test_a_1d_lake_on_a_strong_jitter_stays_at_rest():
    """0.3 dx in 1D, 40 s: 5.9e-2 m/s from 3e-9 with the adjoint coupling alone; with
    shifting it stays at its start (the shift's weakest coefficient that held it, 0.01, left
    it at 1.95x; the default is 0.03)."""
    start, end = _jittered_lake(1, 200, 0.02, 0.3, 40.0)
    assert end <= 2.0 * start


def test_a_1d_jittered_lake_grows_without_shifting():
    """What the shift is for: the same 0.1 dx lake with ``shifting=0`` grows (3e-9 -> 1-2e-3
    m/s in 40 s, measured; 2.3x in the first 10 s), so the tests above pass because of the
    shift, not because the arrangement is benign: over the 40 s it grows well beyond 100x."""
    start, end = _jittered_lake(1, 200, 0.02, 0.1, 40.0, shifting=0.0)
    assert end >= 100.0 * start


def test_a_2d_lake_on_a_structured_jitter_stays_at_rest():
    """A 2D lake (24 x 24 particles, dx = 0.05, 0.727 m over the background 0.5 m) whose
    particles are moved by 0.6 dx (frac(0.919 k + phase) - 1/2) per axis, k the particle's
    lattice index: offsets that step smoothly and jump once every twelve particles. With the
    adjoint coupling alone it grew from 4e-9 to 3-6e-4 m/s in 20 s; with shifting it
    decays (3.6e-10 m/s at 20 s, finding 13)."""
    n, dx = 24, 0.05
    k = np.arange(n * n)
    position = np.column_stack([(k % n + 0.5) * dx, (k // n + 0.5) * dx])
    for a in range(2):
        position[:, a] += 0.6 * dx * (((k * 7919 + a * 104_729) % 1000) / 1000.0 - 0.5)
    position %= n * dx
    start, end = _lake_at_rest(position, n * dx, dx * dx, 20.0, np.random.default_rng(0))
    assert end <= 2.0 * start
