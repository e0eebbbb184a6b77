"""A small finite-volume solver of the 1D nonlinear shallow-water equations over a bed.

    h_t + (h u)_x = 0,    (h u)_t + (h u^2 + g h^2 / 2)_x = -g h z_x,

with wetting and drying, between two reflective walls. It is a converged-grid *reference*
for the SPH code (``bench/runup_reference.py``), so it is kept short and textbook:

- hydrostatic reconstruction (Audusse, Bouchut, Bristeau, Klein & Perthame 2004, SIAM J.
  Sci. Comput. 25): well balanced (a lake at rest, also with emerged bed, is kept to
  round-off) and positive under the CFL condition;
- HLL flux with the two-rarefaction wave-speed estimates and the dry-bed speeds u +- 2c
  (Toro 2001, "Shock-capturing methods for free-surface shallow flows", ch. 10);
- second order in space by MUSCL: limited slopes (MC or minmod) of the depth h, the
  surface eta = h + z and the velocity u; the bed at a face is eta - h, so a flat surface
  stays flat at every face. Dry cells (h <= dry_tol) are not reconstructed (their face
  values are their centre values): a dry cell's extrapolated bed could otherwise dip under
  a neighbouring still surface and let water flow over an emerged bed. A wet cell next to
  a dry one is reconstructed (first order there leaves films of water behind a receding
  shoreline on a slope: Thacker's shoreline 0.1 m off at dx = 0.005 instead of dx / 2);
- SSP-RK2 (Heun) in time, dt = cfl dx / max |wave speed| over all faces and cells;
- u = 2 h q / (h^2 + max(h^2, dry_tol^2)) (Kurganov & Petrova 2007) and u = 0 where
  h <= dry_tol, where also q is set to 0.

The wall is a mirror: two ghost cells with h, z copied and u reversed, so the mass flux
through it is exactly zero and the volume is conserved to round-off. The left end can be
a generating-absorbing boundary instead (``inflow``): its ghost cells carry the incident
wave's incoming Riemann invariant u + 2 sqrt(g h) and the first cell's outgoing one
u - 2 sqrt(g h), the characteristic condition that lets what the domain sends back leave
(exact for a linear wave; a nonlinear one is reflected at O(a/h)^2). The bed is taken at
the cell centres. Everything is vectorised over the cells.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Solution", "solve"]


@dataclass
class Solution:
    """The state at time ``t``: cell centres ``x``, bed ``z``, depth ``h``, discharge ``hu``
    (all [m] or [m^2/s]), the number of steps, ``records`` (what the callback returned at
    t = 0 and after each step, ``None`` dropped) and ``clipped`` (water volume added by
    clipping negative depths to 0 [m^2]; 0 unless positivity failed)."""

    x: np.ndarray
    z: np.ndarray
    h: np.ndarray
    hu: np.ndarray
    dx: float
    t: float = 0.0
    steps: int = 0
    records: list = field(default_factory=list)
    clipped: float = 0.0

    @property
    def eta(self) -> np.ndarray:
        return self.h + self.z

    @property
    def volume(self) -> float:
        return float(np.sum(self.h) * self.dx)


def _minmod(a, b):
    return np.where(a * b > 0.0, np.sign(a) * np.minimum(np.abs(a), np.abs(b)), 0.0)


def _mc(a, b):
    """Monotonised central limiter: minmod(2a, (a + b)/2, 2b)."""
    return _minmod(_minmod(2.0 * a, 2.0 * b), 0.5 * (a + b))


LIMITERS = {"mc": _mc, "minmod": _minmod}


def _pad(a, sign=1.0):
    """Two mirrored ghost cells at each wall."""
    return np.concatenate([sign * a[1::-1], a, sign * a[:-3:-1]])  # sign only on ghosts


def _velocity(h, q, dry_tol):
    u = 2.0 * h * q / (h * h + np.maximum(h * h, dry_tol * dry_tol) + 1e-300)
    return np.where(h > dry_tol, u, 0.0)


def _hll(hl, ul, hr, ur, g):
    """HLL fluxes (mass, momentum) and the two wave speeds at each face."""
    cl, cr = np.sqrt(g * hl), np.sqrt(g * hr)
    u_star = 0.5 * (ul + ur) + cl - cr
    c_star = np.maximum(0.0, 0.5 * (cl + cr) + 0.25 * (ul - ur))
    sl = np.where(hl > 0.0, np.minimum(ul - cl, u_star - c_star), ur - 2.0 * cr)
    sr = np.where(hr > 0.0, np.maximum(ur + cr, u_star + c_star), ul + 2.0 * cl)
    ql, qr = hl * ul, hr * ur
    fl = (ql, ql * ul + 0.5 * g * hl * hl)
    fr = (qr, qr * ur + 0.5 * g * hr * hr)
    span = sr - sl
    wet = (hl > 0.0) | (hr > 0.0)
    span = np.where(wet & (span > 0.0), span, 1.0)
    fluxes = []
    for f_l, f_r, u_l, u_r in ((fl[0], fr[0], hl, hr), (fl[1], fr[1], ql, qr)):
        mid = (sr * f_l - sl * f_r + sl * sr * (u_r - u_l)) / span
        f = np.where(sl >= 0.0, f_l, np.where(sr <= 0.0, f_r, mid))
        fluxes.append(np.where(wet, f, 0.0))
    return fluxes[0], fluxes[1], np.where(wet, np.maximum(np.abs(sl), np.abs(sr)), 0.0)


def _rhs(h, q, z_pad, dx, g, dry_tol, limiter, left=None):
    """d(h, q)/dt on the interior cells, and the largest wave speed; ``left`` (depth,
    velocity) of the incident wave at the left end, or ``None`` for a wall there."""
    u = _velocity(h, q, dry_tol)
    hp, up = _pad(h), _pad(u, -1.0)
    if left is not None:
        incoming = left[1] + 2.0 * np.sqrt(g * left[0])
        outgoing = u[0] - 2.0 * np.sqrt(g * h[0])
        hp[:2] = ((incoming - outgoing) / 4.0) ** 2 / g
        up[:2] = 0.5 * (incoming + outgoing)
    ep = hp + z_pad
    # slopes in padded cells 1 .. n+2 (interior plus one ghost on each side)
    wet = hp[1:-1] > dry_tol
    slope = {}
    for name, a in (("h", hp), ("e", ep), ("u", up)):
        s = limiter(a[1:-1] - a[:-2], a[2:] - a[1:-1])
        slope[name] = np.where(wet, 0.5 * s, 0.0)
    hc, ec, uc = hp[1:-1], ep[1:-1], up[1:-1]
    h_minus = np.maximum(hc - slope["h"], 0.0)   # value at a cell's left face
    h_plus = np.maximum(hc + slope["h"], 0.0)    # ... and at its right face
    e_minus, e_plus = ec - slope["e"], ec + slope["e"]
    z_minus, z_plus = e_minus - h_minus, e_plus - h_plus
    u_minus, u_plus = uc - slope["u"], uc + slope["u"]
    # faces 0 .. n: left state from padded cell f+1, right state from padded cell f+2
    el, er = e_plus[:-1], e_minus[1:]
    z_face = np.maximum(z_plus[:-1], z_minus[1:])
    hl, hr = np.maximum(0.0, el - z_face), np.maximum(0.0, er - z_face)
    ul, ur = u_plus[:-1], u_minus[1:]
    fm, fq, speed = _hll(hl, ul, hr, ur, g)
    # interior cell i: right face i+1 (own plus state), left face i (own minus state)
    hi_plus, hi_minus = h_plus[1:-1], h_minus[1:-1]
    right = fq[1:] + 0.5 * g * (hi_plus**2 - hl[1:] ** 2)
    left = fq[:-1] + 0.5 * g * (hi_minus**2 - hr[:-1] ** 2)
    source = 0.5 * g * (hi_minus + hi_plus) * (z_minus[1:-1] - z_plus[1:-1])
    dh = -(fm[1:] - fm[:-1]) / dx
    dq = -(right - left - source) / dx
    cell_speed = np.abs(u) + np.sqrt(g * h)
    return dh, dq, max(float(speed.max()), float(cell_speed.max()))


def solve(
    grid,
    bed: Callable[[np.ndarray], np.ndarray],
    h0: Callable[[np.ndarray], np.ndarray],
    u0: Callable[[np.ndarray], np.ndarray] | None,
    t_end: float,
    *,
    gravity: float = 9.81,
    cfl: float = 0.45,
    dry_tol: float = 1e-8,
    limiter: str = "mc",
    callback: Callable[[float, Solution], object] | None = None,
    max_steps: int = 10_000_000,
    inflow: Callable[[float], tuple[float, float]] | None = None,
) -> Solution:
    """Solve from t = 0 to ``t_end`` between walls at both ends (or an inflow at the left).

    Parameters
    ----------
    grid : array_like or (lo, hi, cells)
        The cell edges (uniformly spaced) or the domain and the number of cells.
    bed, h0, u0 : callable
        ``x -> array`` at the cell centres: bed elevation z, initial depth (negative values
        are clipped to 0) and velocity (``None``: at rest).
    t_end : float
        End time [s].
    cfl : float
        dt = cfl dx / max wave speed; <= 0.5 keeps the depth positive.
    limiter : {"mc", "minmod"}
    callback : callable, optional
        ``callback(t, solution)`` at t = 0 and after every step; what it returns (if not
        ``None``) is appended to ``Solution.records``. Do not modify the arrays.
    inflow : callable, optional
        ``inflow(t) -> (depth, velocity)`` of the incident wave at the left end [m, m/s]:
        the left end generates it and absorbs what comes back (see the module's text).

    Returns
    -------
    Solution
    """
    if isinstance(grid, tuple) and len(grid) == 3:
        lo, hi, cells = grid
        edges = np.linspace(float(lo), float(hi), int(cells) + 1)
    else:
        edges = np.asarray(grid, dtype=float)
    widths = np.diff(edges)
    dx = float(widths.mean())
    if edges.size < 4 or not np.allclose(widths, dx, rtol=1e-9, atol=0.0):
        raise ValueError("need at least 3 uniformly spaced cells")
    g, lim = float(gravity), LIMITERS[limiter]
    x = 0.5 * (edges[1:] + edges[:-1])
    z = np.asarray(bed(x), dtype=float) * np.ones_like(x)
    h = np.maximum(np.asarray(h0(x), dtype=float) * np.ones_like(x), 0.0)
    u = np.zeros_like(x) if u0 is None else np.asarray(u0(x), dtype=float) * np.ones_like(x)
    q = np.where(h > dry_tol, h * u, 0.0)
    sol = Solution(x=x, z=z, h=h, hu=q, dx=dx)
    z_pad = _pad(z)

    def record():
        if callback is not None:
            out = callback(sol.t, sol)
            if out is not None:
                sol.records.append(out)

    def clean(h_new, q_new):
        negative = h_new < 0.0
        if negative.any():
            sol.clipped -= float(h_new[negative].sum()) * dx
            h_new = np.maximum(h_new, 0.0)
        return h_new, np.where(h_new > dry_tol, q_new, 0.0)

    record()
    while sol.t < t_end and sol.steps < max_steps:
        h, q = sol.h, sol.hu
        left = None if inflow is None else inflow(sol.t)
        dh, dq, speed = _rhs(h, q, z_pad, dx, g, dry_tol, lim, left)
        dt = t_end - sol.t if speed <= 0.0 else min(cfl * dx / speed, t_end - sol.t)
        h1, q1 = clean(h + dt * dh, q + dt * dq)
        left = None if inflow is None else inflow(sol.t + dt)
        dh1, dq1, _ = _rhs(h1, q1, z_pad, dx, g, dry_tol, lim, left)
        sol.h, sol.hu = clean(0.5 * (h + h1 + dt * dh1), 0.5 * (q + q1 + dt * dq1))
        sol.t = t_end if t_end - sol.t - dt <= 1e-14 * max(1.0, t_end) else sol.t + dt
        sol.steps += 1
        record()
    return sol
