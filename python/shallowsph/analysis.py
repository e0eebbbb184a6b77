"""Exact solutions of the shallow-water equations to compare simulations against."""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ._radial import radial_shallow_water

__all__ = ["dalembert", "stoker", "stoker_star_state", "radial_shallow_water", "ritter",
           "thacker_planar", "thacker_radial"]


def dalembert(
    x,
    t: float,
    eta0: Callable[[np.ndarray], np.ndarray],
    depth: float = 1.0,
    gravity: float = 9.81,
):
    """Linear solution for an initial hump ``eta0`` released at rest on an infinite domain.

    The hump splits into two halves travelling at +-c, c = sqrt(g H):
    ``eta = (eta0(x - c t) + eta0(x + c t)) / 2``, ``u = sqrt(g/H) (eta0(x - c t) - eta0(x + c t)) / 2``.
    Exact for the linearised equations; the nonlinear solution differs by O(a/H).

    Parameters
    ----------
    x : array_like
        Positions [m].
    t : float
        Time [s].
    eta0 : callable
        Initial elevation, ``x -> eta`` on 1-D arrays [m].
    depth, gravity : float
        Still-water depth H [m] and g [m/s^2].

    Returns
    -------
    eta, u : numpy.ndarray
        Surface elevation [m] and velocity [m/s] at ``x``.
    """
    x = np.asarray(x, dtype=np.float64)
    c = math.sqrt(gravity * depth)
    right, left = eta0(x - c * t), eta0(x + c * t)
    return 0.5 * (right + left), 0.5 * math.sqrt(gravity / depth) * (right - left)


def stoker_star_state(h_left: float, h_right: float, gravity: float = 9.81):
    """Depth and velocity between the rarefaction and the bore of a wet dam break.

    Solves 2 (sqrt(g hL) - sqrt(g h)) = (h - hR) sqrt(g (h + hR) / (2 h hR)) for h by
    bisection (the left side falls and the right side rises with h on [hR, hL]).

    Returns
    -------
    h_star, u_star : float
        [m], [m/s]
    """
    if not (h_left > h_right > 0):
        raise ValueError(f"need h_left > h_right > 0, got {h_left} and {h_right}")
    g = gravity

    def residual(h):
        rarefaction = 2.0 * (math.sqrt(g * h_left) - math.sqrt(g * h))
        shock = (h - h_right) * math.sqrt(g * (h + h_right) / (2.0 * h * h_right))
        return rarefaction - shock

    lo, hi = h_right, h_left
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if residual(mid) > 0:
            lo = mid
        else:
            hi = mid
    h = 0.5 * (lo + hi)
    return h, 2.0 * (math.sqrt(g * h_left) - math.sqrt(g * h))


def stoker(x, t: float, h_left: float, h_right: float, x_dam: float = 0.0, gravity: float = 9.81):
    """Stoker's exact solution of the dam break onto still water of depth ``h_right``.

    A rarefaction moves left into the reservoir, a bore right into the tail water (Stoker
    1957). Valid until either wave reaches a wall.

    Parameters
    ----------
    x : array_like
        Positions [m].
    t : float
        Time after the dam is removed [s], > 0.
    h_left, h_right : float
        Depths upstream and downstream [m], h_left > h_right > 0.
    x_dam : float
        Position of the dam [m].

    Returns
    -------
    h, u : numpy.ndarray
        Depth [m] and velocity [m/s] at ``x``.
    """
    if t <= 0:
        raise ValueError(f"`t` must be > 0, got {t}")
    g = gravity
    x = np.asarray(x, dtype=np.float64)
    h_star, u_star = stoker_star_state(h_left, h_right, gravity)
    c_left, c_star = math.sqrt(g * h_left), math.sqrt(g * h_star)
    shock_speed = h_star * u_star / (h_star - h_right)
    xi = (x - x_dam) / t
    h = np.where(xi < -c_left, h_left, np.where(xi < u_star - c_star, 0.0, np.where(xi < shock_speed, h_star, h_right)))
    u = np.where((xi >= u_star - c_star) & (xi < shock_speed), u_star, 0.0)
    fan = (xi >= -c_left) & (xi < u_star - c_star)
    h = np.where(fan, (2.0 * c_left - xi) ** 2 / (9.0 * g), h)
    u = np.where(fan, 2.0 / 3.0 * (xi + c_left), u)
    return h, u


def ritter(x, t: float, h0: float, x_dam: float = 0.0, gravity: float = 9.81):
    """Ritter's exact solution of the dam break onto a dry flat bed.

    Parameters
    ----------
    x : array_like
        Positions [m].
    t : float
        Time after the dam is removed [s], > 0.
    h0 : float
        Depth behind the dam (at ``x < x_dam``) [m].

    Returns
    -------
    depth, velocity : numpy.ndarray
        [m] and [m/s]; the front is at ``x_dam + 2 sqrt(g h0) t``, where the depth is 0.
    """
    x = np.asarray(x, dtype=float) - x_dam
    c0 = np.sqrt(gravity * h0)
    xi = x / t
    fan = (xi >= -c0) & (xi <= 2 * c0)
    depth = np.where(xi < -c0, h0, np.where(fan, (2 * c0 - xi) ** 2 / (9 * gravity), 0.0))
    velocity = np.where(fan, 2.0 / 3.0 * (xi + c0), 0.0)
    return depth, velocity


def thacker_planar(x, t: float, a: float, h0: float, amplitude: float, gravity: float = 9.81):
    """Thacker's planar oscillation in a parabolic bowl (Thacker 1981; SWASHES, Delestre et
    al. 2013): the bed z_b = h0 (r^2 / a^2 - 1) about the origin, a planar surface tilting
    along x and a uniform current u = amplitude sin(omega t), omega = sqrt(2 g h0) / a.

    Parameters
    ----------
    x : array_like
        x coordinates [m] (the solution does not depend on y, also in a 2D bowl).
    t : float
        Time [s].
    a : float
        The bowl's radius at the still level [m].
    h0 : float
        Depth at the centre at rest [m].
    amplitude : float
        The current's amplitude [m/s].

    Returns
    -------
    surface : numpy.ndarray
        Surface elevation eta [m] where the water is (compare where ``surface > bed``).
    velocity : float
        The uniform current u [m/s].
    shorelines : tuple of float
        The x of the two shorelines on the axis y = 0 [m].
    """
    omega = np.sqrt(2 * gravity * h0) / a
    alpha = amplitude * omega / gravity * np.cos(omega * t)
    beta = amplitude**2 / (2 * gravity) * np.sin(omega * t) ** 2
    surface = -alpha * np.asarray(x, dtype=float) + beta
    # h0 x^2 / a^2 - h0 = -alpha x + beta
    qa, qb, qc = h0 / a**2, alpha, -h0 - beta
    root = np.sqrt(qb * qb - 4 * qa * qc)
    return surface, amplitude * np.sin(omega * t), ((-qb - root) / (2 * qa), (-qb + root) / (2 * qa))


def thacker_radial(r, t: float, a: float, h0: float, r0: float, gravity: float = 9.81):
    """Thacker's radially symmetric oscillation in a paraboloid (Thacker 1981; SWASHES,
    Delestre et al. 2013): the bed z_b = h0 (r^2 / a^2 - 1), a curved surface breathing in
    and out with omega = sqrt(8 g h0) / a; ``r0`` sets its amplitude through SWASHES'
    A = (a^2 - r0^2) / (a^2 + r0^2). The water starts at rest.

    Returns
    -------
    surface : numpy.ndarray
        Surface elevation eta(r, t) [m] (compare where it lies above the bed).
    radial_velocity : numpy.ndarray
        u_r(r, t) [m/s].
    shoreline : float
        The shoreline's radius [m].
    """
    r = np.asarray(r, dtype=float)
    omega = np.sqrt(8 * gravity * h0) / a
    big = (a**2 - r0**2) / (a**2 + r0**2)
    q = 1 - big * np.cos(omega * t)
    surface = h0 * (np.sqrt(1 - big**2) / q - 1 - r**2 / a**2 * ((1 - big**2) / q**2 - 1))
    velocity = omega * r * big * np.sin(omega * t) / (2 * q)
    shoreline = a * np.sqrt(q / np.sqrt(1 - big**2))
    return surface, velocity, shoreline
