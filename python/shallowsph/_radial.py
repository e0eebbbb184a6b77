"""A fine finite-volume solution of the axisymmetric shallow-water equations, the reference
for 2D radial cases (a Gaussian hump, a cylindrical dam break).

    h_t + (h u)_r = -h u / r
    (h u)_t + (h u^2 + g h^2 / 2)_r = -h u^2 / r

on cells of width ``dr`` over [0, r_max], HLL fluxes between MUSCL (minmod) reconstructions,
SSP-RK2 in time at Courant number 0.4, a reflecting centre and a wall at r_max. Second order
in smooth flow; with dr = 2.5 mm its error on the radial Gaussian of docs/scheme.md is below
1e-4 of the wave peak, far under any SPH error it is compared with.
"""

from __future__ import annotations

import numpy as np

__all__ = ["radial_shallow_water"]


def _minmod(a, b):
    return np.where(a * b > 0.0, np.where(np.abs(a) < np.abs(b), a, b), 0.0)


def radial_shallow_water(depth, velocity=None, *, until: float, r_max: float,
                         dr: float = 2.5e-3, gravity: float = 9.81, courant: float = 0.4):
    """Depth and radial velocity at ``t = until`` of an axisymmetric initial state.

    Parameters
    ----------
    depth : callable
        ``depth(r) -> h`` [m] at radii ``r`` (M,) [m], > 0.
    velocity : callable, optional
        ``velocity(r) -> u`` radial velocity [m/s]; default at rest.
    until : float
        End time [s].
    r_max : float
        Outer radius [m], a wall; take it beyond where the waves reach by ``until``.
    dr : float, default 2.5e-3
        Cell width [m].

    Returns
    -------
    r, h, u : numpy.ndarray
        Cell centres [m], depth [m] and radial velocity [m/s] at ``until``.
    """
    n = int(round(r_max / dr))
    r = (np.arange(n) + 0.5) * dr
    faces = np.arange(n + 1) * dr
    h = np.asarray(depth(r), dtype=float)
    u = np.zeros(n) if velocity is None else np.asarray(velocity(r), dtype=float)
    q = h * u
    g = gravity

    def rates(h, q):
        u = q / h
        # Ghost cells: mirrored velocity at the centre and at the wall.
        hg = np.concatenate([[h[1], h[0]], h, [h[-1], h[-2]]])
        ug = np.concatenate([[-u[1], -u[0]], u, [-u[-1], -u[-2]]])
        dh = _minmod(hg[1:-1] - hg[:-2], hg[2:] - hg[1:-1])
        du = _minmod(ug[1:-1] - ug[:-2], ug[2:] - ug[1:-1])
        # Left and right states at the n + 1 faces (cells 1 .. n + 2 of the padded arrays).
        hl, hr = (hg[1:-1] + 0.5 * dh)[:-1], (hg[1:-1] - 0.5 * dh)[1:]
        ul, ur = (ug[1:-1] + 0.5 * du)[:-1], (ug[1:-1] - 0.5 * du)[1:]
        cl, cr = np.sqrt(g * hl), np.sqrt(g * hr)
        sl = np.minimum(ul - cl, ur - cr)
        sr = np.maximum(ul + cl, ur + cr)
        fl = np.stack([hl * ul, hl * ul**2 + 0.5 * g * hl**2])
        fr = np.stack([hr * ur, hr * ur**2 + 0.5 * g * hr**2])
        ql, qr = np.stack([hl, hl * ul]), np.stack([hr, hr * ur])
        hll = (sr * fl - sl * fr + sl * sr * (qr - ql)) / np.where(sr - sl > 0, sr - sl, 1.0)
        flux = np.where(sl >= 0, fl, np.where(sr <= 0, fr, hll))
        # Area-weighted divergence in cylindrical cells; the pressure's geometric term
        # g h^2 / (2 r) balances the face-area difference of the pressure flux.
        area = faces
        volume = 0.5 * (faces[1:] ** 2 - faces[:-1] ** 2)
        dmass = -(area[1:] * flux[0, 1:] - area[:-1] * flux[0, :-1]) / volume
        pressure = 0.5 * g * h**2
        dmom = (-(area[1:] * flux[1, 1:] - area[:-1] * flux[1, :-1])
                + pressure * (area[1:] - area[:-1])) / volume
        return dmass, dmom

    t = 0.0
    while t < until:
        c = np.max(np.abs(q / h) + np.sqrt(g * h))
        dt = min(courant * dr / c, until - t)
        a1, b1 = rates(h, q)
        h1, q1 = h + dt * a1, q + dt * b1
        a2, b2 = rates(h1, q1)
        h, q = 0.5 * (h + h1 + dt * a2), 0.5 * (q + q1 + dt * b2)
        t += dt
    return r, h, q / h
