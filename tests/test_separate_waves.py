"""Separating incident and reflected waves from gauge records (issue 12, a numerical wave tank):
:func:`shallowsph.analysis.separate_waves` (Goda & Suzuki 1976) and
:func:`shallowsph.analysis.separate_waves_ls` (Mansard & Funke 1980).

The synthetic records are sums of incident a_i cos(k x - omega t + p_i) and reflected
a_r cos(k x + omega t + p_r) components at frequencies of the records' FFT grid (a whole
number of periods in the record). The separation is then exact in exact arithmetic, so the
tolerances are round-off: 1e-10 relative to the largest amplitude, which leaves several
orders of magnitude over the ~1e-15 of the FFT and of exp(i k x), also after the
1 / |sin(k spacing)| <= 3.2 amplification of the solve. The time phases omega t_j =
2 pi n j / N are reduced modulo 2 pi in integers, so that the signal itself carries no
round-off growing with the record's length. Records with noise are held to bounds from the
noise level instead (explained where used).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import xarray as xr
from hypothesis import example, given
from hypothesis import strategies as st

import shallowsph as ss
from shallowsph.analysis import WaveSeparation, separate_waves, separate_waves_ls

G = 9.81
ROUND_OFF = 1e-10


def linear_k(omega, depth, gravity=G):
    """k from omega^2 = g k tanh(k h) by bisection on y tanh(y) = omega^2 h / g (independent
    of the package's Newton iteration): 200 halvings of [sqrt(x), x + 1] reach round-off."""
    x = np.atleast_1d(np.asarray(omega, dtype=float) ** 2 * depth / gravity)
    lo, hi = np.sqrt(x) * (1 - 1e-12), x + 1.0  # y tanh y <= y^2 and >= y - 1 bracket y
    lo = np.minimum(lo, hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        above = mid * np.tanh(mid) > x
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    return 0.5 * (lo + hi) / depth


def wavenumber(omega, depth, dispersion):
    if dispersion == "shallow":
        return np.asarray(omega, dtype=float) / math.sqrt(G * depth)
    return linear_k(omega, depth)


def k_scalar(omega, depth, dispersion):
    return float(np.ravel(wavenumber(omega, depth, dispersion))[0])


def record(x, n_samples, dt, components, depth, dispersion, t0=0.0):
    """Surface elevation at x [m] over n_samples samples every dt from t0 [s].

    components: (bin, a_i, p_i, a_r, p_r); bin n has omega = 2 pi n / (N dt). With t0 = 0 the
    time phase is reduced modulo 2 pi in integers."""
    j = np.arange(n_samples, dtype=np.int64)
    eta = np.zeros(n_samples)
    for n, a_i, p_i, a_r, p_r in components:
        omega = 2 * np.pi * n / (n_samples * dt)
        k = k_scalar(omega, depth, dispersion)
        if t0 == 0.0:
            theta = 2 * np.pi * ((n * j) % n_samples) / n_samples
        else:
            theta = omega * (t0 + j * dt)
        eta += a_i * np.cos(k * x - theta + p_i) + a_r * np.cos(k * x + theta + p_r)
    return eta


def expected(components, n_bins):
    """The exact complex amplitudes A_I = a_i exp(-i p_i), A_R = a_r exp(i p_r) per bin."""
    a_i, a_r = np.zeros(n_bins, complex), np.zeros(n_bins, complex)
    for n, ai, pi, ar, pr in components:
        a_i[n] += ai * np.exp(-1j * pi)
        a_r[n] += ar * np.exp(1j * pr)
    return a_i, a_r


# --- A regular wave ----------------------------------------------------------------------------

DEPTH = 0.4
PERIOD = 1.2
PERIODS, PER_PERIOD = 8, 32
N = PERIODS * PER_PERIOD
DT = PERIOD / PER_PERIOD
BIN = PERIODS  # the wave's frequency 1 / PERIOD is bin 8 of the FFT


def regular(reflection, dispersion, fraction=0.2):
    """Gauges a at 0 and b at fraction * L; a_i = 0.02 m, phases 0.7 and -2.1."""
    omega = 2 * np.pi / PERIOD
    k = k_scalar(omega, DEPTH, dispersion)
    spacing = fraction * 2 * np.pi / k
    wave = [(BIN, 0.02, 0.7, 0.02 * reflection, -2.1)]
    a = record(0.0, N, DT, wave, DEPTH, dispersion)
    b = record(spacing, N, DT, wave, DEPTH, dispersion)
    return a, b, spacing, wave


@pytest.mark.parametrize("dispersion", ["shallow", "linear"])
@pytest.mark.parametrize("reflection", [0.0, 0.1, 0.5, 1.0])
def test_a_regular_wave_is_separated_to_round_off(reflection, dispersion):
    """Over a whole number of periods the wave sits in one FFT bin: its amplitudes, phases,
    heights and the coefficient come out to round-off (1e-10 of a_i), and every other valid
    bin holds nothing."""
    a, b, spacing, wave = regular(reflection, dispersion)
    r = separate_waves(a, b, spacing, DEPTH, dt=DT, dispersion=dispersion)
    assert isinstance(r, WaveSeparation)
    tol = ROUND_OFF * 0.02
    assert r.frequency[BIN] == pytest.approx(1 / PERIOD, rel=1e-14)
    assert r.peak_frequency == pytest.approx(1 / PERIOD, rel=1e-14)
    assert r.valid[BIN]
    assert abs(r.incident_amplitude - 0.02) <= tol
    assert abs(r.reflected_amplitude - 0.02 * reflection) <= tol
    assert abs(r.reflection - reflection) <= ROUND_OFF
    assert abs(r.coefficient[BIN] - reflection) <= ROUND_OFF
    assert abs(r.reflection_at(1 / PERIOD) - reflection) <= ROUND_OFF
    assert abs(r.incident_complex[BIN] - 0.02 * np.exp(-0.7j)) <= tol
    if reflection:
        assert abs(r.reflected_complex[BIN] - 0.02 * reflection * np.exp(-2.1j)) <= tol
    # Hm0 = 4 sqrt(m0) = 2 sqrt(2) a for a regular wave.
    assert r.incident_height == pytest.approx(2 * math.sqrt(2) * 0.02, rel=ROUND_OFF)
    assert abs(r.reflected_height - 2 * math.sqrt(2) * 0.02 * reflection) <= tol
    others = r.valid.copy()
    others[BIN] = False
    assert np.max(r.incident[others]) <= tol and np.max(r.reflected[others]) <= tol
    assert np.all(np.isnan(r.incident[~r.valid])) and np.all(np.isnan(r.reflected[~r.valid]))
    assert not r.valid[0] and not r.valid[-1]  # the mean and the Nyquist frequency
    k = wavenumber(2 * np.pi * r.frequency, DEPTH, dispersion)
    assert r.wavenumber[0] == 0.0
    np.testing.assert_allclose(r.wavenumber[1:], k[1:], rtol=1e-13, atol=0)


def test_the_dispersion_relation_matters_for_short_waves():
    """At kh = 1.3 (shallow-water theory is 23 % off in k), separating a linear-theory wave
    with "shallow" misplaces the phases: the default is no substitute for laboratory data."""
    a, b, spacing, _ = regular(0.5, "linear")
    wrong = separate_waves(a, b, spacing, DEPTH, dt=DT)
    assert abs(wrong.reflection - 0.5) > 0.05


@pytest.mark.parametrize("reflection", [0.1, 0.5, 1.0])
def test_the_incident_wave_travels_from_gauge_a_to_gauge_b(reflection):
    """Swapping the records makes the reflected wave the incident one: the amplitudes swap
    exactly and the coefficient inverts. In the least-squares version negating the positions
    does the same, with the complex amplitudes swapped exactly."""
    a, b, spacing, _ = regular(reflection, "shallow")
    forward = separate_waves(a, b, spacing, DEPTH, dt=DT)
    backward = separate_waves(b, a, spacing, DEPTH, dt=DT)
    tol = ROUND_OFF * 0.02
    assert abs(backward.incident[BIN] - forward.reflected[BIN]) <= tol
    assert abs(backward.reflected[BIN] - forward.incident[BIN]) <= tol
    assert backward.reflection_at(1 / PERIOD) == pytest.approx(1 / reflection, rel=ROUND_OFF)
    ls = separate_waves_ls([a, b], [0.0, spacing], DEPTH, dt=DT)
    flipped = separate_waves_ls([a, b], [0.0, -spacing], DEPTH, dt=DT)
    v = ls.valid
    assert np.array_equal(flipped.valid, v)
    assert np.max(np.abs(flipped.incident_complex[v] - ls.reflected_complex[v])) <= tol
    assert np.max(np.abs(flipped.reflected_complex[v] - ls.incident_complex[v])) <= tol


def test_a_whole_number_of_half_wavelengths_is_not_valid():
    """At spacing = L / 2 Goda's system is singular: the wave's bin is marked invalid (NaN)
    and left out, and with no valid bin carrying the wave nothing is incident."""
    a, b, spacing, _ = regular(0.5, "shallow", fraction=0.5)
    r = separate_waves(a, b, spacing, DEPTH, dt=DT)
    assert not r.valid[BIN]
    assert np.isnan(r.incident[BIN]) and np.isnan(r.coefficient[BIN])
    assert math.isnan(r.reflection_at(1 / PERIOD))
    # Just inside Goda's range 0.05 < s / L < 0.45 it is valid; the threshold is adjustable.
    a, b, spacing, _ = regular(0.5, "shallow", fraction=0.46)
    assert not separate_waves(a, b, spacing, DEPTH, dt=DT).valid[BIN]
    assert separate_waves(a, b, spacing, DEPTH, dt=DT, min_sin=0.1).valid[BIN]
    a, b, spacing, _ = regular(0.5, "shallow", fraction=0.44)
    assert separate_waves(a, b, spacing, DEPTH, dt=DT).valid[BIN]


def test_dataarrays_carry_their_times():
    """DataArrays with a `time` coordinate (or a run file's `gauge_time`) need no dt; the
    phases refer to t = 0 of that coordinate, here 3.7 s before the first sample. The
    record's times are computed in floating point (omega t up to 60), hence 1e-10."""
    t0 = 3.7
    wave = [(BIN, 0.02, 0.7, 0.01, -2.1)]
    k = 2 * np.pi / PERIOD / math.sqrt(G * DEPTH)
    spacing = 0.2 * 2 * np.pi / k
    t = t0 + np.arange(N) * DT
    a = xr.DataArray(record(0.0, N, DT, wave, DEPTH, "shallow", t0=t0), dims="time",
                     coords={"time": t})
    b = xr.DataArray(record(spacing, N, DT, wave, DEPTH, "shallow", t0=t0),
                     dims="gauge_time", coords={"gauge_time": t})
    r = separate_waves(a, b, spacing, DEPTH)
    tol = ROUND_OFF * 0.02
    assert abs(r.incident_complex[BIN] - 0.02 * np.exp(-0.7j)) <= tol
    assert abs(r.reflected_complex[BIN] - 0.01 * np.exp(-2.1j)) <= tol
    assert separate_waves(a, b, spacing, DEPTH, dt=DT).reflection == pytest.approx(0.5, rel=1e-10)
    # A run file's 2D gauge_eta (gauge_time, gauge) goes to the least-squares version as is.
    both = xr.DataArray(np.stack([a.values, b.values], axis=1), dims=("gauge_time", "gauge"),
                        coords={"gauge_time": t, "gauge": ["a", "b"]})
    ls = separate_waves_ls(both, [0.0, spacing], DEPTH)
    assert abs(ls.incident_complex[BIN] - r.incident_complex[BIN]) <= tol
    with pytest.raises(ValueError, match="`dt`"):
        separate_waves(a, b, spacing, DEPTH, dt=1.5 * DT)
    # Dates: the phases refer to the first sample.
    dates = np.datetime64("2024-05-01T12:00") + (np.arange(N) * DT * 1e9).astype("timedelta64[ns]")
    wave0 = [(BIN, 0.02, 0.7, 0.01, -2.1)]
    a0 = xr.DataArray(record(0.0, N, DT, wave0, DEPTH, "shallow"), dims="time",
                      coords={"time": dates})
    b0 = xr.DataArray(record(spacing, N, DT, wave0, DEPTH, "shallow"), dims="time",
                      coords={"time": dates})
    r0 = separate_waves(a0, b0, spacing, DEPTH)
    assert abs(r0.incident_complex[BIN] - 0.02 * np.exp(-0.7j)) <= tol


def test_the_result_is_frozen():
    a, b, spacing, _ = regular(0.5, "shallow")
    r = separate_waves(a, b, spacing, DEPTH, dt=DT)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.band = (0.0, 1.0)
    with pytest.raises(ValueError):
        r.incident[BIN] = 1.0
    assert "separate_waves" in ss.analysis.__all__ and "WaveSeparation" in ss.analysis.__all__


# --- An irregular sea --------------------------------------------------------------------------

SEA_N, SEA_DT, SEA_DEPTH, SEA_SPACING = 2048, 0.05, 0.3, 0.5


def irregular_sea(seed=12, count=40):
    """Components on 40 distinct random bins of 0.1 ... 2 Hz with random amplitudes
    (1 ... 10 mm), phases and a coefficient R(f) = 0.2 + 0.3 f rising with frequency."""
    rng = np.random.default_rng(seed)
    df = 1 / (SEA_N * SEA_DT)
    bins = rng.choice(np.arange(int(0.1 / df), int(2.0 / df)), size=count, replace=False)
    components = []
    for n in bins:
        a_i = rng.uniform(1e-3, 1e-2)
        components.append((int(n), a_i, rng.uniform(0, 2 * np.pi),
                           (0.2 + 0.3 * n * df) * a_i, rng.uniform(0, 2 * np.pi)))
    a = record(0.0, SEA_N, SEA_DT, components, SEA_DEPTH, "shallow")
    b = record(SEA_SPACING, SEA_N, SEA_DT, components, SEA_DEPTH, "shallow")
    return a, b, components


def test_an_irregular_sea_is_separated_per_frequency_and_in_bulk():
    """Every valid component bin gives its coefficient to round-off, and the bulk coefficient
    is sqrt(sum a_r^2 / sum a_i^2) over the valid bins (also within a band). Some of the
    components fall where the gauges are near a whole number of half wavelengths apart:
    those bins are NaN and left out."""
    a, b, components = irregular_sea()
    r = separate_waves(a, b, SEA_SPACING, SEA_DEPTH, dt=SEA_DT)
    a_i, a_r = expected(components, len(r.frequency))
    bins = np.array([c[0] for c in components])
    on, off = bins[r.valid[bins]], bins[~r.valid[bins]]
    assert len(on) >= 20 and len(off) >= 3  # both kinds are exercised
    scale = 1e-2
    assert np.max(np.abs(r.incident_complex[on] - a_i[on])) <= ROUND_OFF * scale
    assert np.max(np.abs(r.reflected_complex[on] - a_r[on])) <= ROUND_OFF * scale
    true = np.abs(a_r[on]) / np.abs(a_i[on])
    # The coefficient's error is that of the amplitudes over a_i >= 1 mm.
    np.testing.assert_allclose(r.coefficient[on], true, rtol=0, atol=ROUND_OFF * scale / 1e-3 * 2)
    np.testing.assert_allclose(r.reflection_at(r.frequency[on]), r.coefficient[on])
    assert np.all(np.isnan(r.coefficient[off]))
    bulk = math.sqrt(np.sum(np.abs(a_r[on]) ** 2) / np.sum(np.abs(a_i[on]) ** 2))
    assert r.reflection == pytest.approx(bulk, rel=1e-9)
    m0 = 0.5 * np.sum(np.abs(a_i[on]) ** 2)
    assert r.incident_height == pytest.approx(4 * math.sqrt(m0), rel=1e-9)
    band = (0.5, 1.0)
    banded = separate_waves(a, b, SEA_SPACING, SEA_DEPTH, dt=SEA_DT, band=band)
    inside = on[(r.frequency[on] >= band[0]) & (r.frequency[on] <= band[1])]
    assert len(inside) >= 3
    bulk = math.sqrt(np.sum(np.abs(a_r[inside]) ** 2) / np.sum(np.abs(a_i[inside]) ** 2))
    assert banded.reflection == pytest.approx(bulk, rel=1e-9)
    assert band[0] <= banded.peak_frequency <= band[1]
    np.testing.assert_array_equal(banded.valid, r.valid)  # the band only selects
    above = separate_waves(a, b, SEA_SPACING, SEA_DEPTH, dt=SEA_DT, band=(band[0], math.inf))
    upper = on[r.frequency[on] >= band[0]]
    bulk = math.sqrt(np.sum(np.abs(a_r[upper]) ** 2) / np.sum(np.abs(a_i[upper]) ** 2))
    assert above.reflection == pytest.approx(bulk, rel=1e-9)


def test_noise_enters_by_the_noise_level_over_sin():
    """White noise of standard deviation sigma per sample puts a circular complex Gaussian
    of variance 4 sigma^2 / N into each gauge's one-sided amplitude, so Goda's solve errs by
    variance v = 2 sigma^2 / (N sin^2(k s)) per bin: |error| > 6 sqrt(v) has probability
    exp(-36) per bin. In bulk, sqrt(2 E) is the 2-norm of the amplitudes over the valid bins,
    which moves by at most the norm of the errors, sqrt(sum v) (twice that as the bound: a
    chi-square of ~1000 degrees of freedom stays well within it)."""
    a, b, components = irregular_sea()
    sigma = 2e-4
    rng = np.random.default_rng(7)
    r = separate_waves(a + sigma * rng.standard_normal(SEA_N),
                       b + sigma * rng.standard_normal(SEA_N), SEA_SPACING, SEA_DEPTH, dt=SEA_DT)
    a_i, a_r = expected(components, len(r.frequency))
    v = r.valid
    variance = 2 * sigma**2 / (SEA_N * np.sin(r.wavenumber[v] * SEA_SPACING) ** 2)
    assert np.all(np.abs(r.incident_complex[v] - a_i[v]) <= 6 * np.sqrt(variance))
    assert np.all(np.abs(r.reflected_complex[v] - a_r[v]) <= 6 * np.sqrt(variance))
    eps = 2 * math.sqrt(np.sum(variance))
    norm_i, norm_r = np.linalg.norm(a_i[v]), np.linalg.norm(a_r[v])
    assert (norm_r - eps) / (norm_i + eps) <= r.reflection <= (norm_r + eps) / (norm_i - eps)
    assert abs(r.reflection - norm_r / norm_i) > 0  # the noise is seen, not lost


# --- The property: exact separation of anything on the FFT grid -------------------------------

def _bins_and_dt(log2_n, depth, spacing, dispersion, ref_fraction, spacing_over_l):
    """A reference bin n_ref and the dt that puts spacing / L = spacing_over_l there."""
    n = 2**log2_n
    n_ref = 1 + int(ref_fraction * (n // 2 - 2))
    k = 2 * np.pi * spacing_over_l / spacing
    omega = k * math.sqrt(G * depth) if dispersion == "shallow" else math.sqrt(
        G * k * math.tanh(k * depth))
    return n, n_ref, n_ref * 2 * np.pi / (n * omega)


@given(
    log2_n=st.integers(5, 12),
    depth=st.floats(0.01, 100.0),
    spacing=st.floats(0.01, 100.0),
    dispersion=st.sampled_from(["shallow", "linear"]),
    ref_fraction=st.floats(0.0, 1.0),
    spacing_over_l=st.floats(0.06, 0.44),
    components=st.lists(st.tuples(st.floats(-2.0, 2.0), st.floats(1e-3, 1.0),
                                  st.floats(0.0, 2.0), st.floats(0.0, 2 * np.pi),
                                  st.floats(0.0, 2 * np.pi)), min_size=1, max_size=6),
)
@example(log2_n=16, depth=2.0, spacing=1.5, dispersion="linear", ref_fraction=0.3,
         spacing_over_l=0.25, components=[(0.0, 0.5, 0.4, 1.0, 2.0), (0.7, 0.2, 1.0, 3.0, 0.5),
                                          (-1.3, 0.05, 0.0, 0.1, 0.2)])
@example(log2_n=16, depth=0.05, spacing=0.3, dispersion="shallow", ref_fraction=0.01,
         spacing_over_l=0.1, components=[(0.0, 0.01, 1.0, 4.0, 5.0), (1.9, 0.3, 0.5, 0.1, 6.0)])
# At the default threshold exactly (bin 3 at spacing / L = 0.05): both versions agree on it.
@example(log2_n=6, depth=8.0, spacing=43.75, dispersion="shallow", ref_fraction=0.46875,
         spacing_over_l=0.25, components=[(0.0, 1.0, 0.0, 0.0, 0.0)])
def test_any_wave_on_the_fft_grid_is_separated_exactly(log2_n, depth, spacing, dispersion,
                                                       ref_fraction, spacing_over_l, components):
    """Random amplitudes (a_r up to twice a_i), phases, depths, spacings and frequencies on
    the FFT grid within a factor 4 of a reference bin (so that k s stays below ~50 and the
    round-off in exp(i k s) near 1e-14), at bins where |sin(k s)| >= 0.35 (clear of the
    default threshold 0.309): Goda's and the two-gauge least squares give the amplitudes to
    1e-10 of the largest one, and nothing elsewhere. The two examples are 2**16-sample
    records (the long-run cases)."""
    n, n_ref, dt = _bins_and_dt(log2_n, depth, spacing, dispersion, ref_fraction, spacing_over_l)
    waves = []
    for i, (octave, a_i, ratio, p_i, p_r) in enumerate(components):
        b = n_ref if i == 0 else int(np.clip(round(n_ref * 2.0**octave), 1, n // 2 - 1))
        k = k_scalar(2 * np.pi * b / (n * dt), depth, dispersion)
        if i == 0 or abs(math.sin(k * spacing)) >= 0.35:
            waves.append((b, a_i, p_i, ratio * a_i, p_r))
    a = record(0.0, n, dt, waves, depth, dispersion)
    b = record(spacing, n, dt, waves, depth, dispersion)
    r = separate_waves(a, b, spacing, depth, dt=dt, dispersion=dispersion)
    a_i, a_r = expected(waves, len(r.frequency))
    bins = sorted({w[0] for w in waves})
    assert r.valid[bins].all()
    tol = ROUND_OFF * max(max(w[1], w[3]) for w in waves)
    v = r.valid
    assert np.max(np.abs(r.incident_complex[v] - a_i[v])) <= tol
    assert np.max(np.abs(r.reflected_complex[v] - a_r[v])) <= tol
    ok = np.abs(a_i[bins]) > 1e-3 * tol / ROUND_OFF  # not two components cancelling
    c = np.abs(a_r[bins]) / np.where(ok, np.abs(a_i[bins]), 1.0)
    bound = tol * (1 + c) / np.where(ok, np.abs(a_i[bins]), 1.0)
    assert np.all(np.abs(r.coefficient[bins] - c)[ok] <= bound[ok])
    np.testing.assert_allclose(r.wavenumber[bins],
                               wavenumber(2 * np.pi * r.frequency[bins], depth, dispersion),
                               rtol=1e-13)
    ls = separate_waves_ls(np.stack([a, b]), [0.0, spacing], depth, dt=dt, dispersion=dispersion)
    assert np.array_equal(ls.valid, r.valid)
    assert np.max(np.abs(ls.incident_complex[v] - r.incident_complex[v])) <= tol
    assert np.max(np.abs(ls.reflected_complex[v] - r.reflected_complex[v])) <= tol


# --- Least squares over more gauges ------------------------------------------------------------

def test_a_third_gauge_rescues_a_singular_pair():
    """Gauges at 0, L/2 and 0.8 L: the pair (0, L/2) is singular at the wave's frequency
    (Goda's bin is invalid), the three together are not (the validity measure
    sqrt(1 - |mean exp(2 i k x)|^2) is 0.90), and the amplitudes come out to round-off."""
    omega = 2 * np.pi / PERIOD
    k = omega / math.sqrt(G * DEPTH)
    length = 2 * np.pi / k
    wave = [(BIN, 0.02, 0.7, 0.008, -2.1)]
    x = [0.0, 0.5 * length, 0.8 * length]
    records = [record(xm, N, DT, wave, DEPTH, "shallow") for xm in x]
    assert not separate_waves(records[0], records[1], x[1], DEPTH, dt=DT).valid[BIN]
    r = separate_waves_ls(records, x, DEPTH, dt=DT)
    tol = ROUND_OFF * 0.02
    assert r.valid[BIN]
    assert abs(r.incident_complex[BIN] - 0.02 * np.exp(-0.7j)) <= tol
    assert abs(r.reflected_complex[BIN] - 0.008 * np.exp(-2.1j)) <= tol
    assert abs(r.reflection - 0.4) <= ROUND_OFF
    # Order does not matter: the same gauges listed otherwise give the same fit.
    shuffled = separate_waves_ls([records[2], records[0], records[1]], [x[2], x[0], x[1]],
                                 DEPTH, dt=DT)
    assert abs(shuffled.incident_complex[BIN] - r.incident_complex[BIN]) <= tol


def test_two_gauge_least_squares_is_goda():
    """With two gauges the least-squares fit is the exact solve: the same valid bins and the
    same complex amplitudes to round-off (1e-12 of the largest amplitude, here through the
    normal equations, whose conditioning is at worst (1 + 0.95) / (1 - 0.95) = 40). Gauges at
    x0 and x0 + s give the same spectra, the phases moved by exp(-+ i k x0)."""
    a, b, _ = irregular_sea()
    goda = separate_waves(a, b, SEA_SPACING, SEA_DEPTH, dt=SEA_DT)
    ls = separate_waves_ls(np.stack([a, b]), [0.0, SEA_SPACING], SEA_DEPTH, dt=SEA_DT)
    v = goda.valid
    assert np.array_equal(ls.valid, v)
    assert np.max(np.abs(ls.incident_complex[v] - goda.incident_complex[v])) <= 1e-12 * 1e-2
    assert np.max(np.abs(ls.reflected_complex[v] - goda.reflected_complex[v])) <= 1e-12 * 1e-2
    assert ls.reflection == pytest.approx(goda.reflection, rel=1e-12)
    x0 = 3.25
    moved = separate_waves_ls([a, b], [x0, x0 + SEA_SPACING], SEA_DEPTH, dt=SEA_DT)
    assert np.array_equal(moved.valid, v)
    k = goda.wavenumber[v]
    assert np.max(np.abs(moved.incident_complex[v] * np.exp(-1j * k * x0)
                         - goda.incident_complex[v])) <= 1e-12 * 1e-2
    assert np.max(np.abs(moved.reflected_complex[v] * np.exp(1j * k * x0)
                         - goda.reflected_complex[v])) <= 1e-12 * 1e-2


def test_more_gauges_average_the_noise_down():
    """Four gauges instead of two over the same noisy sea: the fit's errors on the valid
    bins, against the exact amplitudes, are smaller in the mean (least squares over twice
    the data roughly halves the error variance)."""
    a, b, components = irregular_sea()
    sigma = 2e-4
    rng = np.random.default_rng(3)
    x = [0.0, SEA_SPACING, 1.3 * SEA_SPACING, 2.1 * SEA_SPACING]
    records = [record(xm, SEA_N, SEA_DT, components, SEA_DEPTH, "shallow")
               + sigma * rng.standard_normal(SEA_N) for xm in x]
    two = separate_waves(records[0], records[1], SEA_SPACING, SEA_DEPTH, dt=SEA_DT)
    four = separate_waves_ls(records, x, SEA_DEPTH, dt=SEA_DT)
    a_i, _ = expected(components, len(two.frequency))
    both = two.valid & four.valid
    err2 = np.mean(np.abs(two.incident_complex[both] - a_i[both]) ** 2)
    err4 = np.mean(np.abs(four.incident_complex[both] - a_i[both]) ** 2)
    assert err4 < 0.8 * err2


# --- Bad inputs --------------------------------------------------------------------------------

def _bad_cases():
    a, b, s, _ = regular(0.5, "shallow")
    t = np.arange(N) * DT
    uneven = t.copy()
    uneven[10] += 0.3 * DT
    nan_b = b.copy()
    nan_b[5] = np.nan
    inf_a = a.copy()
    inf_a[0] = np.inf
    go = separate_waves
    return {
        "different lengths": (lambda: go(a[:-1], b, s, DEPTH, dt=DT), "`gauge_b`"),
        "7 samples": (lambda: go(a[:7], b[:7], s, DEPTH, dt=DT), "`gauge_a` has 7 samples"),
        "nan": (lambda: go(a, nan_b, s, DEPTH, dt=DT), "`gauge_b` holds 1 non-finite"),
        "inf": (lambda: go(inf_a, b, s, DEPTH, dt=DT), "`gauge_a` holds 1 non-finite"),
        "2D gauge": (lambda: go(np.stack([a, b]), b, s, DEPTH, dt=DT), "`gauge_a` must be a 1D"),
        "text gauge": (lambda: go(["x"] * N, b, s, DEPTH, dt=DT), "`gauge_a`"),
        "zero spacing": (lambda: go(a, b, 0.0, DEPTH, dt=DT), "`spacing`"),
        "negative spacing": (lambda: go(a, b, -s, DEPTH, dt=DT), "swap the records"),
        "nan spacing": (lambda: go(a, b, np.nan, DEPTH, dt=DT), "`spacing`"),
        "inf spacing": (lambda: go(a, b, np.inf, DEPTH, dt=DT), "`spacing`"),
        "text spacing": (lambda: go(a, b, "1", DEPTH, dt=DT), "`spacing`"),
        "zero depth": (lambda: go(a, b, s, 0.0, dt=DT), "`depth`"),
        "negative depth": (lambda: go(a, b, s, -1.0, dt=DT), "`depth`"),
        "nan depth": (lambda: go(a, b, s, np.nan, dt=DT), "`depth`"),
        "no dt": (lambda: go(a, b, s, DEPTH), "`dt` is required"),
        "zero dt": (lambda: go(a, b, s, DEPTH, dt=0.0), "`dt`"),
        "gravity": (lambda: go(a, b, s, DEPTH, dt=DT, gravity=-9.81), "`gravity`"),
        "uneven time": (lambda: go(xr.DataArray(a, dims="time", coords={"time": uneven}),
                                   xr.DataArray(b, dims="time", coords={"time": uneven}), s,
                                   DEPTH), "`gauge_a`'s `time` coordinate is not uniform"),
        "no time coordinate": (lambda: go(xr.DataArray(a, dims="time"), b, s, DEPTH),
                               "`gauge_a` is a DataArray without a `time` coordinate"),
        "other times": (lambda: go(xr.DataArray(a, dims="time", coords={"time": t}),
                                   xr.DataArray(b, dims="time", coords={"time": t + 1.0}), s,
                                   DEPTH), "`gauge_b` is sampled at other times"),
        "dispersion": (lambda: go(a, b, s, DEPTH, dt=DT, dispersion="deep"), "`dispersion`"),
        "band order": (lambda: go(a, b, s, DEPTH, dt=DT, band=(1.0, 0.5)), "`band`"),
        "band shape": (lambda: go(a, b, s, DEPTH, dt=DT, band=0.5), "`band`"),
        "empty band": (lambda: go(a, b, s, DEPTH, dt=DT, band=(0.01, 0.02)), "`band`"),
        "min_sin": (lambda: go(a, b, s, DEPTH, dt=DT, min_sin=1.0), "`min_sin`"),
        "ls one gauge": (lambda: separate_waves_ls([a], [0.0], DEPTH, dt=DT),
                         "`records` must hold at least 2"),
        "ls 1D records": (lambda: separate_waves_ls(a, [0.0], DEPTH, dt=DT), "`records`"),
        "ls duplicate positions": (lambda: separate_waves_ls([a, b, b], [0.0, s, s], DEPTH, dt=DT),
                                   "`positions` must be distinct"),
        "ls positions count": (lambda: separate_waves_ls([a, b], [0.0, s, 2 * s], DEPTH, dt=DT),
                               "`positions`"),
        "ls nan position": (lambda: separate_waves_ls([a, b], [0.0, np.nan], DEPTH, dt=DT),
                            "`positions`"),
        "ls lengths": (lambda: separate_waves_ls([a, b[:-3]], [0.0, s], DEPTH, dt=DT),
                       "`records[1]`"),
        "ls nan": (lambda: separate_waves_ls([a, nan_b], [0.0, s], DEPTH, dt=DT), "`records[1]`"),
        "ls no dt": (lambda: separate_waves_ls([a, b], [0.0, s], DEPTH), "`dt` is required"),
        "ls depth": (lambda: separate_waves_ls([a, b], [0.0, s], 0.0, dt=DT), "`depth`"),
        "ls dispersion": (lambda: separate_waves_ls([a, b], [0.0, s], DEPTH, dt=DT,
                                                    dispersion=None), "`dispersion`"),
    }


BAD = _bad_cases()


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_a_value_error_naming_the_argument(case):
    call, message = BAD[case]
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        call()


def test_a_frequency_off_the_grid_is_refused():
    a, b, s, _ = regular(0.5, "shallow")
    r = separate_waves(a, b, s, DEPTH, dt=DT)
    with pytest.raises(ValueError, match="`frequency`"):
        r.reflection_at(100.0)
