"""Exact solutions of the shallow-water equations to compare simulations against.

Also the separation of incident and reflected waves from gauge records, for a numerical
wave tank: :func:`separate_waves` (two gauges) and :func:`separate_waves_ls` (M gauges).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from typing import Callable, Optional

import numpy as np

from ._radial import radial_shallow_water

__all__ = ["dalembert", "stoker", "stoker_star_state", "radial_shallow_water", "ritter",
           "thacker_planar", "thacker_radial", "separate_waves", "separate_waves_ls",
           "WaveSeparation"]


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


# --- Separating incident and reflected waves (issue 12: a numerical wave tank) ---------------

#: Goda & Suzuki's (1976) recommended range 0.05 < spacing / L < 0.45 as a bound on
#: |sin(k spacing)|: sin(0.05 * 2 pi) = 0.309. It is the default ``min_sin``.
GODA_MIN_SIN = math.sin(0.1 * math.pi)

_DISPERSIONS = ("shallow", "linear")


@dataclasses.dataclass(frozen=True, eq=False)
class WaveSeparation:
    """Incident and reflected wave spectra, from :func:`separate_waves` or
    :func:`separate_waves_ls`.

    Each frequency ``f`` of the records' FFT grid (``n / (T dt)``, n = 0 ... T // 2) carries
    an incident component ``Re(A_I exp(i (omega t - k x)))``, travelling towards +x (from
    gauge a to gauge b), and a reflected one ``Re(A_R exp(i (omega t + k x)))``, travelling
    towards -x, with omega = 2 pi f, t the time from the first sample (from zero of a
    ``time`` coordinate) and x the position (gauge a at x = 0 for :func:`separate_waves`).

    Attributes
    ----------
    frequency : numpy.ndarray, shape (F,)
        The FFT frequencies [Hz], 0 to the Nyquist frequency.
    incident, reflected : numpy.ndarray, shape (F,)
        One-sided amplitude spectra |A_I|, |A_R| [m]: a cosine of amplitude a at a frequency
        of the grid gives a in its bin. NaN where not ``valid``.
    valid : numpy.ndarray of bool, shape (F,)
        Frequencies where the separation is determined: not 0, not the Nyquist frequency and
        the gauges are not (close to) a whole number of half wavelengths apart (see
        ``min_sin`` of :func:`separate_waves`).
    incident_complex, reflected_complex : numpy.ndarray of complex, shape (F,)
        A_I, A_R [m] (amplitude and phase); NaN where not ``valid``.
    wavenumber : numpy.ndarray, shape (F,)
        k at each frequency from the dispersion relation used [rad/m].
    band : tuple of float or None
        The frequency band [Hz] the bulk quantities are taken over (None: all of them).

    The derived quantities are properties: ``coefficient`` (|A_R| / |A_I| per frequency)
    and :meth:`reflection_at`; over the valid frequencies in ``band``, ``reflection``
    (sqrt(E_R / E_I)), ``incident_energy``, ``reflected_energy`` (m0 [m^2]),
    ``incident_height``, ``reflected_height`` (Hm0 = 4 sqrt(m0) [m]), ``peak_frequency``
    and ``incident_amplitude``, ``reflected_amplitude`` (at the peak [m]).
    """

    frequency: np.ndarray
    incident: np.ndarray
    reflected: np.ndarray
    valid: np.ndarray
    incident_complex: np.ndarray
    reflected_complex: np.ndarray
    wavenumber: np.ndarray
    band: Optional[tuple] = None

    @property
    def in_band(self) -> np.ndarray:
        """The valid frequencies within ``band`` (all valid ones without a band), shape (F,)."""
        mask = self.valid.copy()
        if self.band is not None:
            mask &= (self.frequency >= self.band[0]) & (self.frequency <= self.band[1])
        return mask

    @property
    def coefficient(self) -> np.ndarray:
        """The reflection coefficient per frequency, |A_R| / |A_I|, shape (F,) [-]; NaN where
        not valid or where nothing is incident. Meaningful only where the incident wave
        carries energy well above the records' noise."""
        out = np.full(self.frequency.shape, np.nan)
        ok = self.valid & (self.incident > 0)
        out[ok] = self.reflected[ok] / self.incident[ok]
        return out

    @property
    def incident_energy(self) -> float:
        """m0 of the incident wave, sum of |A_I|^2 / 2 over ``in_band`` [m^2] (the variance
        of its surface elevation)."""
        return float(np.sum(0.5 * self.incident[self.in_band] ** 2))

    @property
    def reflected_energy(self) -> float:
        """m0 of the reflected wave, sum of |A_R|^2 / 2 over ``in_band`` [m^2]."""
        return float(np.sum(0.5 * self.reflected[self.in_band] ** 2))

    @property
    def reflection(self) -> float:
        """The bulk reflection coefficient sqrt(E_R / E_I) over ``in_band`` [-] (NaN if
        nothing is incident there). For a regular wave it is a_R / a_I."""
        e_i = self.incident_energy
        return math.sqrt(self.reflected_energy / e_i) if e_i > 0 else math.nan

    @property
    def incident_height(self) -> float:
        """Spectral significant height of the incident wave, Hm0 = 4 sqrt(m0) [m]. For a
        regular wave of amplitude a it is 2 sqrt(2) a (not the height 2 a: use
        ``2 * incident_amplitude`` for that)."""
        return 4.0 * math.sqrt(self.incident_energy)

    @property
    def reflected_height(self) -> float:
        """Hm0 = 4 sqrt(m0) of the reflected wave [m]."""
        return 4.0 * math.sqrt(self.reflected_energy)

    @property
    def peak_frequency(self) -> float:
        """The ``in_band`` frequency where the incident amplitude is largest [Hz] (NaN if
        there is none)."""
        peak = self._peak()
        return math.nan if peak is None else float(self.frequency[peak])

    def _peak(self) -> Optional[int]:
        mask = self.in_band
        if not mask.any():
            return None
        return int(np.flatnonzero(mask)[np.argmax(self.incident[mask])])

    @property
    def incident_amplitude(self) -> float:
        """|A_I| at ``peak_frequency`` [m]: a regular wave's incident amplitude."""
        peak = self._peak()
        return math.nan if peak is None else float(self.incident[peak])

    @property
    def reflected_amplitude(self) -> float:
        """|A_R| at ``peak_frequency`` [m]: a regular wave's reflected amplitude."""
        peak = self._peak()
        return math.nan if peak is None else float(self.reflected[peak])

    def reflection_at(self, frequency):
        """The coefficient |A_R| / |A_I| at the FFT frequency nearest ``frequency`` [Hz]
        (a number or an array of them); NaN where that frequency is not valid."""
        f = np.asarray(frequency, dtype=float)
        df = self.frequency[1] - self.frequency[0]
        top = self.frequency[-1]
        if not np.all(np.isfinite(f)) or np.any(f < -0.5 * df) or np.any(f > top + 0.5 * df):
            raise ValueError(f"`frequency` must lie within 0 ... {top:g} Hz (the records' "
                             f"Nyquist frequency), got {frequency!r}")
        index = np.clip(np.rint(f / df).astype(int), 0, len(self.frequency) - 1)
        out = self.coefficient[index]
        return float(out) if out.ndim == 0 else out


def _wavenumber(omega: np.ndarray, depth: float, gravity: float, dispersion: str) -> np.ndarray:
    """k [rad/m] at angular frequencies ``omega`` [rad/s] >= 0.

    "shallow": k = omega / sqrt(g h); "linear": omega^2 = g k tanh(k h), by Newton's method
    on y tanh(y) = x (y = k h, x = omega^2 h / g) from Eckart's estimate y = x / sqrt(tanh x),
    to round-off (its relative error is below 5 %, and Newton's converges in a few steps).
    """
    omega = np.asarray(omega, dtype=float)
    if dispersion == "shallow":
        return omega / math.sqrt(gravity * depth)
    x = omega**2 * depth / gravity
    y = np.zeros_like(x)
    pos = x > 0
    xp = x[pos]
    yp = xp / np.sqrt(np.tanh(xp))
    for _ in range(60):
        t = np.tanh(yp)
        step = (yp * t - xp) / (t + yp * (1.0 - t * t))
        yp = yp - step
        if np.all(np.abs(step) <= 4 * np.finfo(float).eps * yp):
            break
    y[pos] = yp
    return y / depth


def _positive(name: str, value, what: str, hint: str = "") -> float:
    """A finite real number > 0, as float, or a ValueError naming ``name``."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_))
    v = float(value) if ok else math.nan
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"`{name}` must be {what}, a finite number > 0, got {value!r}{hint}")
    return v


def _is_dataarray(value) -> bool:
    xr = sys.modules.get("xarray")  # not imported: cannot be a DataArray
    return xr is not None and isinstance(value, xr.DataArray)


def _time_dim(name: str, array) -> str:
    """The time dimension of a DataArray: ``time``, or else the one dimension with "time" in
    its name (``gauge_time`` of a run file)."""
    if "time" in array.dims:
        return "time"
    timed = [d for d in array.dims if "time" in str(d)]
    if len(timed) == 1:
        return timed[0]
    raise ValueError(f"`{name}` is a DataArray with dimensions {tuple(array.dims)} and no "
                     f"`time` dimension; rename its time dimension to `time` or pass NumPy "
                     f"arrays with `dt`")


def _times(name: str, array, dim: str):
    """(t0, dt) [s] from a DataArray's time coordinate along ``dim``, checked uniform."""
    if dim not in array.coords:
        raise ValueError(f"`{name}` is a DataArray without a `{dim}` coordinate; assign the "
                         f"sample times [s] (array.assign_coords({dim}=t)) or pass NumPy "
                         f"arrays with `dt`")
    t = np.asarray(array.coords[dim].values)
    if t.dtype.kind == "M":
        t0 = 0.0  # absolute dates: phases refer to the first sample
        t = (t - t[0]) / np.timedelta64(1, "s")
    elif t.dtype.kind == "m":
        t = t / np.timedelta64(1, "s")
        t0 = float(t[0])
    elif t.dtype.kind in "iuf":
        t = t.astype(float)
        t0 = float(t[0])
    else:
        raise ValueError(f"`{name}`'s `{dim}` coordinate must hold numbers [s] or dates, got "
                         f"{t.dtype}")
    if len(t) < 2 or not np.all(np.isfinite(t)):
        raise ValueError(f"`{name}`'s `{dim}` coordinate must hold finite times [s]")
    dt = (t[-1] - t[0]) / (len(t) - 1)
    steps = np.diff(t)
    if not dt > 0 or np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise ValueError(
            f"`{name}`'s `{dim}` coordinate is not uniform (steps from {steps.min():g} to "
            f"{steps.max():g} s, mean {dt:g} s, allowed 1e-6 relative); resample it onto a "
            f"uniform grid (e.g. with array.interp) first")
    return t0, float(dt)


def _values(name: str, values) -> np.ndarray:
    """A record's values as a finite 1D float array of >= 8 samples."""
    try:
        a = np.asarray(values)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"`{name}` must be a 1D series of surface elevations [m]: {exc}") from None
    if a.dtype.kind not in "iuf":
        raise ValueError(f"`{name}` must hold real surface elevations [m], got an array of "
                         f"{a.dtype}")
    a = a.astype(float)
    if a.ndim != 1:
        raise ValueError(f"`{name}` must be a 1D time series, got shape {a.shape}; select one "
                         f"gauge (e.g. ds.gauge_eta.sel(gauge=...))")
    if len(a) < 8:
        raise ValueError(f"`{name}` has {len(a)} samples; the separation needs at least 8 "
                         f"(several per wave period, over a whole number of periods)")
    bad = ~np.isfinite(a)
    if bad.any():
        raise ValueError(f"`{name}` holds {int(bad.sum())} non-finite value(s) (NaN or inf), "
                         f"the first at sample {int(np.argmax(bad))}; fill or cut them first")
    return a


def _records(names, series, dt):
    """The records as an (M, T) array, the time of their first sample t0 and dt [s].

    Plain arrays need ``dt``; DataArrays carry their own times, which must agree with each
    other (and with ``dt`` if given, to 1e-6 relative)."""
    rows, clocks = [], []
    for name, s in zip(names, series):
        if _is_dataarray(s):
            if s.ndim != 1:
                raise ValueError(f"`{name}` must be a 1D time series, got dimensions "
                                 f"{tuple(s.dims)}; select one gauge (e.g. "
                                 f"ds.gauge_eta.sel(gauge=...))")
            clocks.append((name,) + _times(name, s, _time_dim(name, s)))
            s = s.values
        rows.append(_values(name, s))
    lengths = {len(r) for r in rows}
    if len(lengths) > 1:
        sizes = ", ".join(f"`{n}` {len(r)}" for n, r in zip(names, rows))
        raise ValueError(f"the records must have the same number of samples, got {sizes}; "
                         f"cut them to a common time window")
    if dt is not None:
        dt = _positive("dt", dt, "the sampling interval [s]")
    if clocks:
        name0, t0, dt0 = clocks[0]
        for name, t, step in clocks[1:] + ([("dt", t0, dt)] if dt is not None else []):
            if abs(step - dt0) > 1e-6 * dt0 or (name != "dt" and abs(t - t0) > 1e-6 * dt0):
                raise ValueError(f"`{name}` is sampled at other times than `{name0}` (from "
                                 f"{t:g} s every {step:g} s against from {t0:g} s every "
                                 f"{dt0:g} s); the records must be simultaneous")
        return np.array(rows), t0, dt0
    if dt is None:
        raise ValueError("`dt` is required with plain arrays: the sampling interval [s] "
                         "(or pass xarray DataArrays with a `time` coordinate)")
    return np.array(rows), 0.0, dt


def _options(depth, gravity, dispersion, band, min_sin):
    depth = _positive("depth", depth, "the still-water depth [m]")
    gravity = _positive("gravity", gravity, "the gravitational acceleration [m/s^2]")
    if not (isinstance(dispersion, str) and dispersion in _DISPERSIONS):
        raise ValueError(f"`dispersion` must be 'shallow' (k = omega / sqrt(g h)) or 'linear' "
                         f"(omega^2 = g k tanh(k h)), got {dispersion!r}")
    if band is not None:
        try:
            lo, hi = (float(b) for b in band)
        except (TypeError, ValueError):
            raise ValueError(f"`band` must be two frequencies (low, high) [Hz], "
                             f"got {band!r}") from None
        if not (math.isfinite(lo) and 0 <= lo < hi):  # hi may be inf: all above lo
            raise ValueError(f"`band` must be (low, high) [Hz] with 0 <= low < high, got {band!r}")
        band = (lo, hi)
    min_sin = _positive("min_sin", min_sin, "the smallest |sin(k spacing)| accepted")
    if not min_sin < 1:
        raise ValueError(f"`min_sin` must be < 1 (the default {GODA_MIN_SIN:.3f} is Goda's "
                         f"0.05 < spacing / L < 0.45), got {min_sin!r}")
    return depth, gravity, band, min_sin


def _spectrum(records: np.ndarray, t0: float, dt: float):
    """Frequencies [Hz], angular frequencies and one-sided complex amplitudes (M, F) [m]
    referred to t = 0: a sampled Re(A exp(i omega t)) on the FFT grid gives A."""
    n = records.shape[1]
    frequency = np.fft.rfftfreq(n, dt)
    omega = 2.0 * np.pi * frequency
    z = np.fft.rfft(records - records.mean(axis=1, keepdims=True), axis=1) * (2.0 / n)
    if t0 != 0.0:
        z = z * np.exp(-1j * omega * t0)
    return frequency, omega, z


def _result(frequency, k, a_i, a_r, valid, band) -> WaveSeparation:
    if band is not None and not np.any(valid & (frequency >= band[0]) & (frequency <= band[1])):
        raise ValueError(f"`band` {band} Hz holds no valid frequency of the records (their "
                         f"grid is every {frequency[1]:g} Hz up to {frequency[-1]:g} Hz; "
                         f"{int(valid.sum())} are valid); widen it or move the gauges")
    a_i = np.where(valid, a_i, np.nan + 0j)
    a_r = np.where(valid, a_r, np.nan + 0j)
    arrays = [frequency, np.abs(a_i), np.abs(a_r), valid, a_i, a_r, k]
    for a in arrays:
        a.setflags(write=False)
    return WaveSeparation(*arrays, band=band)


def separate_waves(
    gauge_a,
    gauge_b,
    spacing: float,
    depth: float,
    *,
    dt: Optional[float] = None,
    gravity: float = 9.81,
    dispersion: str = "shallow",
    band=None,
    min_sin: float = GODA_MIN_SIN,
) -> WaveSeparation:
    """Incident and reflected waves from two gauges (Goda & Suzuki 1976).

    The incident wave travels from gauge a to gauge b, which is ``spacing`` further along
    its direction (gauge a at x = 0, gauge b at x = ``spacing``); the reflected wave travels
    back from b to a. At each frequency of the records' FFT the complex amplitudes Z_a, Z_b
    are Z_a = A_I + A_R and Z_b = A_I exp(-i k s) + A_R exp(i k s), s = ``spacing``, which
    give A_I = (Z_a exp(i k s) - Z_b) / (2 i sin(k s)), A_R = (Z_b - Z_a exp(-i k s)) /
    (2 i sin(k s)). The determinant vanishes where the gauges are a whole number of half
    wavelengths apart: frequencies with |sin(k s)| < ``min_sin`` are not ``valid`` (NaN),
    nor are 0 and the Nyquist frequency, and none of them enters the bulk quantities.

    The records are not windowed (only their mean is removed): a periodic signal is resolved
    exactly when the records span a whole number of its periods (its frequency is then on
    the FFT grid); otherwise its energy leaks into the neighbouring frequencies, and the
    bulk ``reflection`` over a band around it is the robust measure. Linear theory: the
    waves are assumed small, so that they superpose.

    Parameters
    ----------
    gauge_a, gauge_b : array_like or xarray.DataArray, shape (T,)
        Simultaneous surface elevations [m], T >= 8 samples. Plain arrays are sampled every
        ``dt``; a DataArray's ``time`` coordinate [s] (or its ``gauge_time``, as in a run
        file) gives the times, which must be uniform (to 1e-6 of the step), and phases refer
        to its zero (to the first sample for a coordinate of dates).
    spacing : float
        Distance from gauge a to gauge b [m], > 0, along the incident wave's direction.
    depth : float
        Still-water depth at the gauges [m], > 0.
    dt : float, optional
        Sampling interval [s]; required for plain arrays.
    gravity : float
        g [m/s^2].
    dispersion : {"shallow", "linear"}
        The wavenumber at each frequency: "shallow" k = omega / sqrt(g h), the long waves
        this package's model carries (the default); "linear" omega^2 = g k tanh(k h), for
        laboratory records of shorter waves.
    band : (float, float), optional
        Frequency band [Hz], low <= f <= high (high may be ``math.inf``), for the bulk
        quantities (``reflection``, heights, the peak); default all valid frequencies.
    min_sin : float
        The smallest |sin(k spacing)| accepted, in (0, 1); the default sin(0.1 pi) = 0.309
        is Goda & Suzuki's range 0.05 < spacing / L < 0.45 (and its repetitions at each
        further half wavelength). Noise in the records enters A_I, A_R amplified by about
        1 / |sin(k spacing)|.

    Returns
    -------
    WaveSeparation
        The spectra ``incident``, ``reflected`` [m], ``valid``, the per-frequency
        ``coefficient`` and the bulk ``reflection``, ``incident_height`` ...

    Raises
    ------
    ValueError
        For records of different lengths, of fewer than 8 samples or with non-finite values,
        a ``spacing``, ``depth`` or ``dt`` that is not a finite number > 0, a missing ``dt``,
        a non-uniform time coordinate, an unknown ``dispersion`` or a ``band`` holding no
        valid frequency.

    See Also
    --------
    separate_waves_ls : the least-squares separation over more gauges (Mansard & Funke 1980).
    """
    spacing = _positive("spacing", spacing, "the distance from gauge_a to gauge_b [m]",
                        " (the incident wave travels from gauge_a to gauge_b: swap the "
                        "records if gauge_b is upstream)")
    depth, gravity, band, min_sin = _options(depth, gravity, dispersion, band, min_sin)
    records, t0, dt = _records(("gauge_a", "gauge_b"), (gauge_a, gauge_b), dt)
    frequency, omega, z = _spectrum(records, t0, dt)
    k = _wavenumber(omega, depth, gravity, dispersion)
    phase = np.exp(1j * k * spacing)
    sine = np.sin(k * spacing)
    valid = np.abs(sine) >= min_sin
    valid[0] = False
    if records.shape[1] % 2 == 0:
        valid[-1] = False  # the Nyquist frequency has no phase
    determinant = np.where(valid, 2j * sine, 1.0)
    a_i = (z[0] * phase - z[1]) / determinant
    a_r = (z[1] - z[0] * np.conj(phase)) / determinant
    return _result(frequency, k, a_i, a_r, valid, band)


def separate_waves_ls(
    records,
    positions,
    depth: float,
    *,
    dt: Optional[float] = None,
    gravity: float = 9.81,
    dispersion: str = "shallow",
    band=None,
    min_sin: float = GODA_MIN_SIN,
) -> WaveSeparation:
    """Incident and reflected waves from M >= 2 gauges by least squares (Mansard & Funke 1980).

    At each frequency the gauges' complex amplitudes Z_m = A_I exp(-i k x_m) +
    A_R exp(i k x_m) + e_m are fitted for A_I, A_R minimising sum |e_m|^2 (the normal
    equations, solved in closed form). The incident wave travels towards +x, phases refer to
    x = 0 of ``positions`` (and t = 0 as in :func:`separate_waves`). With two gauges at
    0 and s this is :func:`separate_waves`' exact solve.

    The fit is singular where every gauge pair is a whole number of half wavelengths apart,
    i.e. all exp(2 i k x_m) coincide. A frequency is ``valid`` when
    sqrt(1 - |mean_m exp(2 i k x_m)|^2) = (2 / M) sqrt(sum over pairs of
    sin^2(k (x_m - x_n))) >= ``min_sin``; for two gauges that measure is |sin(k s)|, Goda's
    criterion, and a third gauge keeps a frequency where one pair is singular.

    Parameters
    ----------
    records : array_like of shape (M, T), a sequence of M series, or xarray.DataArray
        Simultaneous surface elevations [m], T >= 8 samples; the series may be DataArrays
        with a ``time`` coordinate, and a 2D DataArray is split along its non-time dimension
        (a run file's ``gauge_eta`` works as is).
    positions : array_like, shape (M,)
        The gauges' positions along the incident wave's direction [m], distinct and finite.
    depth, dt, gravity, dispersion, band, min_sin
        As for :func:`separate_waves`.

    Returns
    -------
    WaveSeparation

    Raises
    ------
    ValueError
        As :func:`separate_waves`, and for fewer than 2 gauges, positions that are not one
        finite number per record or coincide.
    """
    depth, gravity, band, min_sin = _options(depth, gravity, dispersion, band, min_sin)
    if _is_dataarray(records):
        if records.ndim != 2:
            raise ValueError(f"`records` as a DataArray must be 2D (gauge, time), got "
                             f"dimensions {tuple(records.dims)}")
        dim = _time_dim("records", records)
        other = [d for d in records.dims if d != dim][0]
        series = [records.isel({other: m}) for m in range(records.sizes[other])]
    elif isinstance(records, np.ndarray) and records.ndim == 2:
        series = list(records)
    elif isinstance(records, (list, tuple)):
        series = list(records)
    else:
        a = np.asarray(records) if not isinstance(records, (str, bytes)) else np.array([])
        if a.ndim != 2:
            raise ValueError(f"`records` must be shaped (M, T), one row per gauge, or a list "
                             f"of M series, got shape {a.shape}")
        series = list(a)
    if len(series) < 2:
        raise ValueError(f"`records` must hold at least 2 gauges' series, got {len(series)}")
    try:
        x = np.asarray(positions, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`positions` must be numbers [m], got {positions!r}") from None
    if x.shape != (len(series),):
        raise ValueError(f"`positions` must give one position [m] per record ({len(series)}), "
                         f"got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"`positions` must be finite [m], got {x.tolist()}")
    order = np.sort(x)
    if np.any(np.diff(order) == 0):
        raise ValueError(f"`positions` must be distinct (two gauges at one point add nothing "
                         f"to the fit), got {x.tolist()}")
    names = [f"records[{m}]" for m in range(len(series))]
    data, t0, dt = _records(names, series, dt)
    frequency, omega, z = _spectrum(data, t0, dt)
    k = _wavenumber(omega, depth, gravity, dispersion)
    m = float(len(x))
    e = np.exp(1j * np.outer(x, k))  # (M, F): exp(i k x_m)
    s = np.sum(e * e, axis=0)  # sum exp(2 i k x_m)
    # M^2 - |s|^2 = 4 sum over pairs of sin^2(k (x_m - x_n)), free of cancellation; for two
    # gauges the measure is |sin(k s)| exactly as separate_waves has it.
    first, second = np.triu_indices(len(x), 1)
    pairs = 4.0 * np.sum(np.sin(np.outer(x[second] - x[first], k)) ** 2, axis=0)
    valid = np.sqrt(pairs / (m * m)) >= min_sin
    valid[0] = False
    if data.shape[1] % 2 == 0:
        valid[-1] = False
    b_i = np.sum(e * z, axis=0)  # u^H Z with u = exp(-i k x)
    b_r = np.sum(np.conj(e) * z, axis=0)  # v^H Z with v = exp(i k x)
    determinant = np.where(valid, pairs, 1.0)
    a_i = (m * b_i - s * b_r) / determinant
    a_r = (m * b_r - np.conj(s) * b_i) / determinant
    return _result(frequency, k, a_i, a_r, valid, band)
