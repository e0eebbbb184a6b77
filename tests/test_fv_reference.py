"""The finite-volume reference solver (tests/fv1d.py) against exact solutions.

bench/runup_reference.py uses it as a converged-grid reference, so it is checked here on
what that needs: a balanced lake at rest with emerged bed, the dry-bed front, a moving
shoreline on a slope, and the volume. The tolerances follow from the numerics:

- the lake at rest is balanced by the hydrostatic reconstruction exactly, so only
  round-off is left (1e-12 over thousands of steps of O(1) states);
- where the solution has kinks or a wet/dry front, a second-order limited scheme is first
  order in L1: the integrated error is O(dx) times the depth, bounded here by one cell of
  the full depth (mean error <= h dx / L) with each halving of dx gaining order >= 0.8;
- Thacker's oscillation is smooth in the interior and first order at the shoreline:
  mean surface error <= the surface's tilt over one cell (the tilt amplitude times dx / a)
  and order >= 1 per halving; the shoreline within a cell on average, two at worst;
- the mass fluxes telescope and the walls' are exactly zero: the volume is conserved to
  round-off, sqrt(steps cells) eps ~ 1e-14 relative (bounded at 1e-12).
"""

import math

import numpy as np
import pytest

import shallowsph as ss
from fv1d import solve

G = 9.81

LAKES = {  # bed, still level: SWASHES' lakes at rest and a bowl dry at both ends
    "bump": (lambda x: 0.2 * np.exp(-((x - 5.0) ** 2)), 0.5),
    "emerged bump": (lambda x: 0.2 * np.exp(-((x - 5.0) ** 2)), 0.1),
    "step": (lambda x: np.where(x > 6.0, 0.25, 0.0), 0.4),
    "emerged step": (lambda x: np.where(x > 6.0, 0.25, 0.0), 0.2),
    "bowl": (lambda x: 0.05 * (x - 5.0) ** 2 - 0.5, 0.0),
}


@pytest.mark.parametrize("name", list(LAKES))
def test_a_lake_at_rest_stays_at_rest_to_round_off_also_with_emerged_bed(name):
    bed, level = LAKES[name]
    sol = solve((0.0, 10.0, 200), bed, lambda x: level - bed(x), None, 1e9, max_steps=2000)
    assert sol.steps == 2000
    dry = level - sol.z <= 0.0
    assert np.max(np.abs(sol.hu)) <= 1e-12
    assert np.max(np.abs(sol.eta[~dry] - level)) <= 1e-12
    assert np.all(sol.h[dry] == 0.0)
    assert sol.clipped == 0.0


def test_ritters_dry_dam_break_converges_at_first_order():
    h0, t, lo, hi = 1.0, 0.3, -2.0, 3.0
    errors, dxs = [], []
    for cells in (100, 200, 400, 800):
        sol = solve((lo, hi, cells), lambda x: 0.0 * x, lambda x: np.where(x < 0.0, h0, 0.0),
                    None, t)
        exact, _ = ss.analysis.ritter(sol.x, t, h0, x_dam=0.0, gravity=G)
        errors.append(np.mean(np.abs(sol.h - exact)))
        dxs.append(sol.dx)
        front = 2.0 * math.sqrt(G * h0) * t
        assert np.all(sol.h[sol.x > front + sol.dx] == 0.0)  # nothing outruns u + 2c
        assert sol.clipped == 0.0 and sol.h.min() >= 0.0
    errors = np.array(errors)
    assert np.all(errors <= h0 * np.array(dxs) / (hi - lo)), errors
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders >= 0.8), orders


def _thacker(a=1.0, h0=0.5):
    omega = math.sqrt(2 * G * h0) / a
    amplitude = 0.25 * omega * a  # the shoreline moves by amplitude / omega = a / 4
    exact = lambda x, t: ss.analysis.thacker_planar(x, t, a, h0, amplitude, G)
    bed = lambda x: h0 * (x**2 / a**2 - 1.0)
    tilt = amplitude * omega / G * a  # the surface's tilt amplitude over x = a [m]
    return exact, bed, 2 * math.pi / omega, tilt


def test_thackers_planar_oscillation_keeps_its_surface_over_a_period():
    exact, bed, period, tilt = _thacker()
    errors, dxs = [], []
    for cells in (50, 100, 200, 400):
        sol = solve((-2.0, 2.0, cells), bed, lambda x: exact(x, 0.0)[0] - bed(x), None, period)
        surface = exact(sol.x, period)[0]
        wet = surface > sol.z
        errors.append(np.mean(np.abs(sol.eta[wet] - surface[wet])))
        dxs.append(sol.dx)
    errors = np.array(errors)
    assert np.all(errors <= tilt * np.array(dxs) / 1.0), errors
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders >= 1.0), orders


def test_thackers_shoreline_is_tracked_within_a_cell_at_the_runup_threshold():
    """The last cell with h > 1e-5 m (the runup benchmark's shoreline) against the exact
    shorelines at every step of a period."""
    exact, bed, period, _ = _thacker()

    def shoreline_error(t, sol):
        wet = np.flatnonzero(sol.h > 1e-5)
        left, right = exact(np.zeros(1), t)[2]
        return abs(sol.x[wet[0]] - left), abs(sol.x[wet[-1]] - right)

    sol = solve((-2.0, 2.0, 400), bed, lambda x: exact(x, 0.0)[0] - bed(x), None, period,
                callback=shoreline_error)
    errors = np.array(sol.records)
    assert np.mean(errors) <= sol.dx, np.mean(errors) / sol.dx
    assert np.max(errors) <= 2 * sol.dx, np.max(errors) / sol.dx


def test_the_volume_is_conserved_to_round_off_through_wetting_drying_and_walls():
    """Two periods of Thacker's oscillation, and a dam break onto a dry bed over a bump,
    reflecting off both walls for 5 s."""
    exact, bed, period, _ = _thacker()
    bump = lambda x: 0.3 * np.exp(-((x - 2.0) ** 2) / 0.1)
    cases = [
        ((-2.0, 2.0, 200), bed, lambda x: exact(x, 0.0)[0] - bed(x), 2 * period),
        ((0.0, 4.0, 200), bump, lambda x: np.where(x < 1.0, 0.5, 0.0) - bump(x), 5.0),
    ]
    for grid, z, h0, t_end in cases:
        start = solve(grid, z, h0, None, 0.0)
        sol = solve(grid, z, h0, None, t_end)
        assert sol.steps > 500 and sol.clipped == 0.0 and sol.h.min() >= 0.0
        assert np.any(start.h == 0.0)
        assert abs(sol.volume - start.volume) <= 1e-12 * start.volume


def test_the_inflow_boundary_sends_a_wave_in_and_lets_its_reflection_out():
    """A Gaussian pulse (1 mm on 0.5 m) sent in through the characteristic left end runs to
    the far wall and back: on its way in the domain holds it at its amplitude (within the
    limiter's clipping of the crest, first order at an extremum: O(dx / width), 1 % for
    cells of 0.02 m under a pulse 1.8 m wide), and once it has left
    through the same end nothing is left above 1e-3 of it (the boundary is exact for a
    linear wave; the pulse's nonlinearity, a / h = 2e-3, reflects O((a / h)^2))."""
    g, d, a = 9.81, 0.5, 1e-3
    c = math.sqrt(g * d)

    def inflow(t):
        eta = a * math.exp(-(((t - 3.0) / 0.8) ** 2))
        return d + eta, c * eta / d

    peaks = []
    sol = solve((0.0, 20.0, 1000), lambda x: 0.0 * x, lambda x: d + 0.0 * x, None, 30.0,
                inflow=inflow, callback=lambda t, s: peaks.append((t, np.abs(s.h - d).max())))
    peaks = np.array(peaks)
    inside = peaks[(peaks[:, 0] > 6.0) & (peaks[:, 0] < 10.0), 1]
    assert np.all(np.abs(inside / a - 1.0) < 1e-2), inside.min() / a
    assert np.abs(sol.h - d).max() < 1e-3 * a
