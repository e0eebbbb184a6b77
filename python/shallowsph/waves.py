"""Incident waves for generating layers (issue 12): what an
``AbsorbingLayer(incident=...)`` sends into the domain while it absorbs what comes back.

Each wave is a sum of linear long waves of the layer's still depth H (the local
``level - bed`` over a bed), the waves the shallow-water equations carry:

    eta = r(t) sum_k a_k cos(w_k / c n_k . (x - x0) - w_k t + p_k),   c = sqrt(g H),
    v   = r(t) sum_k (c / H) a_k cos(...) n_k,

with x0 the middle of the layer's inner edge, n_k the direction of travel and r(t) a ramp
(1 - cos(pi t / T_r)) / 2 over the first T_r seconds, so the wave starts from rest. The core
evaluates it at every step in the layer (``rust/core/src/boundary/incident.rs``); nothing
calls Python while running. :meth:`RegularWave.at` evaluates the same numbers for analysis.

Any other wave (a focused group, a measured record, a solitary wave) is a callable
``incident(points, t) -> (eta, velocity)``: the core calls it twice a step with the positions
of the particles in the layer (:class:`WaveField` checks what it returns).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from ._checks import integer, is_number, number

__all__ = ["RegularWave", "IrregularWave", "WaveField", "MIN_POINTS_PER_WAVELENGTH", "from_dict"]

#: The finest wave a scene may ask a layer to generate has at least this many particle
#: spacings per wavelength (a long wave of fewer is not carried: the kernel smooths it).
MIN_POINTS_PER_WAVELENGTH = 10


class _Wave:
    """A sum of long-wave components; subclasses give them by :meth:`components`."""

    #: Ramp time [s].
    ramp: float

    def components(self):
        """The components as arrays: amplitudes [m], frequencies [Hz], directions [rad, from
        the layer's inward normal, counterclockwise] and phases [rad]."""
        raise NotImplementedError

    def _check_directions(self) -> None:
        direction = self.components()[2]
        if not np.all(np.abs(direction) < 0.5 * math.pi):
            bad = float(direction[np.argmax(np.abs(direction))])
            raise ValueError(
                f"`direction` must point into the domain, within (-pi/2, pi/2) rad of the "
                f"layer's inward normal; got {bad:g} rad ({math.degrees(bad):g} degrees)"
            )

    @property
    def shortest_period(self) -> float:
        """The period of the highest-frequency component [s]."""
        return float(1.0 / np.max(self.components()[1]))

    @property
    def longest_period(self) -> float:
        """The period of the lowest-frequency component [s]."""
        return float(1.0 / np.min(self.components()[1]))

    def spec(self, inward: float, origin: Sequence[float], dim: int, gravity: float) -> dict:
        """The core's spec of this wave for a layer whose inward normal points at the angle
        ``inward`` [rad] (0 along +x), with the reference point ``origin`` [m]."""
        amplitude, frequency, direction, phase = self.components()
        angles = inward + direction
        if dim == 1:
            unit = np.round(np.cos(angles))[:, None]
        else:
            unit = np.c_[np.cos(angles), np.sin(angles)]
        return dict(amplitude=[float(a) for a in amplitude],
                    omega=[float(2 * math.pi * f) for f in frequency],
                    direction=[float(d) for d in unit.ravel()],
                    phase=[float(p) for p in phase],
                    origin=[float(o) for o in origin], ramp=float(self.ramp),
                    gravity=float(gravity))

    def at(self, points, t: float, depth, *, origin=None, inward: float = 0.0,
           gravity: float = 9.81):
        """The wave at ``points`` (M, dim) [m] and time ``t`` [s] over the still depth
        ``depth`` [m] (a number or (M,)), as a layer whose inward normal points at ``inward``
        [rad] with reference point ``origin`` (default 0) prescribes it.

        Returns
        -------
        eta : numpy.ndarray
            (M,) surface elevation above the still level [m].
        velocity : numpy.ndarray
            (M, dim) [m/s].
        """
        from ._core import incident_wave

        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=np.float64)))
        origin = np.zeros(p.shape[1]) if origin is None else origin
        still = np.ascontiguousarray(np.broadcast_to(np.asarray(depth, dtype=np.float64),
                                                     (len(p),)))
        return incident_wave(self.spec(inward, origin, p.shape[1], gravity), p, float(t), still)


class RegularWave(_Wave):
    """A regular linear long wave, ``eta = amplitude cos(k x - w t + phase)``.

    Parameters
    ----------
    amplitude : float
        Half the wave height [m], > 0.
    period : float
        Wave period T [s], > 0; its wavelength is ``sqrt(g H) T`` in still depth H.
    direction : float, default 0
        Direction of travel [rad] from the layer's inward normal (counterclockwise), within
        (-pi/2, pi/2): 0 sends the wave straight into the domain. Only 0 in 1D.
    phase : float, default 0
        Phase at the middle of the layer's inner edge at t = 0 [rad].
    ramp : float, optional
        Time over which the wave ramps up from rest [s]; default two periods.
    """

    def __init__(self, amplitude: float, period: float, direction: float = 0.0,
                 phase: float = 0.0, ramp: Optional[float] = None):
        self.amplitude = number("amplitude", amplitude, low=0.0, low_open=True)
        self.period = number("period", period, low=0.0, low_open=True)
        self.direction = number("direction", direction)
        self.phase = number("phase", phase)
        self.ramp = 2.0 * self.period if ramp is None else number("ramp", ramp, low=0.0)
        self._check_directions()

    def components(self):
        return (np.array([self.amplitude]), np.array([1.0 / self.period]),
                np.array([self.direction]), np.array([self.phase]))

    def wavelength(self, depth: float, gravity: float = 9.81) -> float:
        """The wavelength in still water of ``depth`` [m]."""
        return math.sqrt(gravity * depth) * self.period

    def to_dict(self) -> dict:
        """Plain data (JSON, TOML) that :func:`from_dict` turns back into this wave."""
        return dict(kind="regular", amplitude=self.amplitude, period=self.period,
                    direction=self.direction, phase=self.phase, ramp=self.ramp)

    def __repr__(self) -> str:
        return (f"RegularWave(amplitude={self.amplitude}, period={self.period}, "
                f"direction={self.direction}, phase={self.phase}, ramp={self.ramp})")

    def __eq__(self, other) -> bool:
        return isinstance(other, RegularWave) and repr(self) == repr(other)


class IrregularWave(_Wave):
    """A sea state: a sum of linear long waves of given frequencies, amplitudes and phases.

    Parameters
    ----------
    frequency : array_like
        Component frequencies [Hz], > 0.
    amplitude : array_like
        Component amplitudes [m], >= 0 (as many).
    phase : array_like, optional
        Component phases [rad]; default random, from ``seed``.
    direction : float or array_like, default 0
        Direction(s) of travel [rad] from the layer's inward normal, within (-pi/2, pi/2).
    ramp : float, optional
        Ramp time [s]; default two periods of the lowest frequency.
    seed : int, default 0
        Seed of the random phases.

    See Also
    --------
    IrregularWave.jonswap : a JONSWAP sea state of given Hs and Tp.
    """

    def __init__(self, frequency, amplitude, phase=None, direction=0.0,
                 ramp: Optional[float] = None, seed: int = 0):
        f = np.atleast_1d(np.asarray(frequency, dtype=float))
        a = np.atleast_1d(np.asarray(amplitude, dtype=float))
        if f.ndim != 1 or len(f) == 0 or a.shape != f.shape:
            raise ValueError(f"`frequency` and `amplitude` must be 1D arrays of the same "
                             f"length, got shapes {f.shape} and {a.shape}")
        if not (np.all(np.isfinite(f)) and np.all(f > 0)):
            raise ValueError("`frequency` must be finite and > 0 [Hz] for every component")
        if not (np.all(np.isfinite(a)) and np.all(a >= 0)) or not np.any(a > 0):
            raise ValueError("`amplitude` must be finite and >= 0 [m], with one > 0")
        self.seed = integer("seed", seed, low=0)
        if phase is None:
            phase = np.random.default_rng(self.seed).uniform(0.0, 2 * math.pi, len(f))
        p = np.atleast_1d(np.asarray(phase, dtype=float))
        if p.shape != f.shape or not np.all(np.isfinite(p)):
            raise ValueError(f"`phase` must be {len(f)} finite numbers [rad], got shape {p.shape}")
        d = np.broadcast_to(np.asarray(direction, dtype=float), f.shape).copy() \
            if is_number(direction) or np.ndim(direction) == 1 else None
        if d is None or not np.all(np.isfinite(d)):
            raise ValueError("`direction` must be a number or one finite number per component")
        keep = a > 0
        self.frequency, self.amplitude, self.phase, self.direction = f[keep], a[keep], p[keep], d[keep]
        self.ramp = 2.0 / float(np.min(self.frequency)) if ramp is None else \
            number("ramp", ramp, low=0.0)
        self._check_directions()

    def components(self):
        return self.amplitude, self.frequency, self.direction, self.phase

    @classmethod
    def jonswap(cls, hs: float, tp: float, gamma: float = 3.3, seed: int = 0, *,
                components: int = 128, band: Sequence[float] = (0.5, 3.0),
                direction: float = 0.0, ramp: Optional[float] = None) -> "IrregularWave":
        """A JONSWAP sea state (Hasselmann et al. 1973) of significant height ``hs`` [m] and
        peak period ``tp`` [s]: ``components`` equally spaced frequencies over ``band`` times
        the peak frequency, amplitudes sqrt(2 S(f) df) with the spectrum scaled so that
        4 sqrt(m0) = hs over them, random phases from ``seed``. ``gamma`` is the peak
        enhancement (3.3 the mean JONSWAP sea; 1 a Pierson-Moskowitz spectrum). The record
        repeats after 1 / df = components / ((band[1] - band[0]) f_p) seconds
        (:attr:`repeat`)."""
        hs = number("hs", hs, low=0.0, low_open=True)
        tp = number("tp", tp, low=0.0, low_open=True)
        gamma = number("gamma", gamma, low=1.0)
        components = integer("components", components, low=1)
        lo, hi = (number("band", b, low=0.0, low_open=True) for b in band)
        if not hi > lo:
            raise ValueError(f"`band` must be (low, high) with high > low, got {tuple(band)}")
        fp = 1.0 / tp
        # Whole multiples of df, so that a record of 1 / df seconds holds each component a
        # whole number of times (it is then on the grid of the record's FFT).
        df = (hi - lo) * fp / components
        f = df * (math.ceil(lo * fp / df - 1e-9) + np.arange(components))
        sigma = np.where(f <= fp, 0.07, 0.09)
        shape = f**-5 * np.exp(-1.25 * (fp / f) ** 4) * gamma ** np.exp(
            -((f - fp) ** 2) / (2 * sigma**2 * fp**2))
        m0 = float(np.sum(shape) * df)
        spectrum = shape * (hs / 4.0) ** 2 / m0
        wave = cls(f, np.sqrt(2 * spectrum * df), direction=direction, ramp=ramp, seed=seed)
        wave.hs, wave.tp, wave.gamma, wave.repeat = hs, tp, gamma, 1.0 / df
        wave._jonswap = dict(kind="jonswap", hs=hs, tp=tp, gamma=gamma, seed=seed,
                             components=components, band=[lo, hi], direction=float(direction),
                             ramp=ramp)
        return wave

    def to_dict(self) -> dict:
        """Plain data (JSON, TOML) that :func:`from_dict` turns back into this wave."""
        if hasattr(self, "_jonswap"):
            return {k: v for k, v in self._jonswap.items() if v is not None}
        return dict(kind="irregular", frequency=self.frequency.tolist(),
                    amplitude=self.amplitude.tolist(), phase=self.phase.tolist(),
                    direction=self.direction.tolist(), ramp=self.ramp, seed=self.seed)

    def __repr__(self) -> str:
        if hasattr(self, "hs"):
            return (f"IrregularWave.jonswap(hs={self.hs}, tp={self.tp}, gamma={self.gamma}, "
                    f"seed={self.seed}, components={len(self.frequency)})")
        return f"IrregularWave({len(self.frequency)} components, seed={self.seed})"

    def __eq__(self, other) -> bool:
        return (isinstance(other, IrregularWave)
                and all(np.array_equal(getattr(self, k), getattr(other, k))
                        for k in ("frequency", "amplitude", "phase", "direction"))
                and self.ramp == other.ramp)


class WaveField:
    """A generating layer's wave given by a function, as the core calls it: ``function(points,
    t)`` with the positions ``points`` (M, dim) [m] of the particles in the layer and the time
    ``t`` [s] must return ``(eta, velocity)``: the surface elevation above the still level
    (M,) [m] and the velocity (M, dim) [m/s] (in 1D also (M,)), finite. The layer relaxes the
    depth to its still depth plus ``eta`` (over a bed, the particle's ``level - bed``) and the
    velocity to ``velocity``; a split layer shares ``eta`` between its axes by the direction of
    ``velocity`` (exact for a wave travelling one way).

    It is called twice a step, with the GIL, so a vectorised NumPy function costs little
    beside the step; the function should start from rest (a ramp), as the built-in waves
    do. A checkpoint cannot hold the function: load one with ``scene=`` the scene that has it.
    """

    def __init__(self, function, side: str, dim: int):
        if not callable(function):
            raise TypeError(f"`boundaries[{side!r}].incident` must be a wave or a callable "
                            f"(points, t) -> (eta, velocity), got {type(function).__name__}")
        self.function, self.side, self.dim = function, side, dim

    def __call__(self, points: np.ndarray, t: float):
        where = f"`boundaries[{self.side!r}].incident`"
        out = self.function(points, t)
        if not (isinstance(out, tuple) and len(out) == 2):
            raise ValueError(f"{where} must return a pair (eta, velocity), got "
                             f"{type(out).__name__}")
        m = len(points)
        eta = np.asarray(out[0])
        velocity = np.asarray(out[1])
        for name, value in (("eta", eta), ("velocity", velocity)):
            if not (np.issubdtype(value.dtype, np.floating) or np.issubdtype(value.dtype, np.integer)):
                raise ValueError(f"{where} returned a {name} of dtype {value.dtype}; it must be "
                                 "real numbers")
        if eta.shape != (m,):
            raise ValueError(f"{where} returned eta of shape {eta.shape} for {m} points; it "
                             f"must have shape ({m},): one surface elevation per point [m]")
        if self.dim == 1 and velocity.shape == (m,):
            velocity = velocity[:, None]
        if velocity.shape != (m, self.dim):
            raise ValueError(f"{where} returned a velocity of shape {velocity.shape} for {m} "
                             f"points; it must have shape ({m}, {self.dim}) [m/s]")
        eta = np.ascontiguousarray(eta, dtype=np.float64)
        velocity = np.ascontiguousarray(velocity, dtype=np.float64)
        if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(velocity))):
            bad = int(np.flatnonzero(~(np.isfinite(eta) & np.all(np.isfinite(velocity), axis=1)))[0])
            raise ValueError(f"{where} returned a non-finite value at t = {t} s at "
                             f"{points[bad].tolist()}: eta = {eta[bad]}, velocity = "
                             f"{velocity[bad].tolist()}")
        return eta, velocity

    def __repr__(self) -> str:
        return f"WaveField({self.function!r}, side={self.side!r})"


def from_dict(data: dict) -> _Wave:
    """The wave of :meth:`RegularWave.to_dict` or :meth:`IrregularWave.to_dict`, or of a
    scene file's ``incident`` table: ``kind`` = "regular" (the keys of
    :class:`RegularWave`; the default when ``period`` is given), "jonswap" (those of
    :meth:`IrregularWave.jonswap`; the default when ``hs`` is given) or "irregular"."""
    data = dict(data)
    kind = data.pop("kind", "regular" if "period" in data else "jonswap" if "hs" in data else None)
    makers = {"regular": RegularWave, "jonswap": IrregularWave.jonswap, "irregular": IrregularWave}
    if kind not in makers:
        raise ValueError(f"an incident wave's `kind` must be one of {', '.join(makers)}, got "
                         f"{kind!r}")
    try:
        return makers[kind](**data)
    except TypeError as exc:
        raise ValueError(f"incident wave of kind {kind!r}: {exc}") from None
