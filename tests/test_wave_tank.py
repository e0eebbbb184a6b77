"""The wave tank (issue 12): generating layers send a wave in and absorb what comes back.

The tolerances follow from the numerics. In the linear regime (a / H = 0.1 %: the NSWE
steepening distance 2 H c / (3 a w) is 1300 m, a hundred wavelengths) a generating layer's
wave falls short by its outer wall's departure, damped once by exp(-int sigma / c) = 5e-5
at the default sigma, plus the scheme's O((k h)^2) smoothing: the issue's bounds (2 %
amplitude, 1 % envelope, 0.5 % reflection) hold with wide margins at 60 points per
wavelength and more; in 2D at 25 points per wavelength the second-order error is ~2 %.
"""

import math
import pathlib
import sys

import numpy as np
import pytest

import shallowsph as ss

ROOT = pathlib.Path(__file__).resolve().parents[1]

G, H = 9.81, 1.0
C = math.sqrt(G * H)


def _flume(dx, period, amplitude, width=1.0, length=6.0, **maker):
    """A flat 1D flume, ``length`` wavelengths long, a maker layer of ``width`` wavelengths
    at x- and an absorbing one at x+."""
    lam = C * period
    wave = ss.RegularWave(amplitude=amplitude, period=period, **maker)
    return ss.Scene(lo=(0.0,), hi=(length * lam,), dx=dx, depth=H,
                    boundaries={"x-": ss.AbsorbingLayer(width=width * lam, incident=wave),
                                "x+": ss.AbsorbingLayer(width=width * lam)}), lam


def _record(sim, points, start, periods, period, per_period=40):
    """eta at ``points`` every period / per_period over ``periods`` whole periods from
    ``start``: (times, (samples, points))."""
    sim.run(until=start)
    times, eta = [], []
    for j in range(periods * per_period):
        sim.run(until=start + j * period / per_period)
        times.append(sim.time)
        eta.append(sim.depth_at(points) - H)
    return np.array(times), np.array(eta)


def _amplitude(times, eta, period):
    """The amplitude at the wave's frequency of each column of ``eta`` (whole periods)."""
    phase = np.exp(2j * math.pi * times / period)
    return np.abs(2 * np.mean(eta * phase[:, None], axis=0))


def test_a_maker_sends_a_regular_wave_down_a_flume_at_its_amplitude():
    """Generation (issue 12's targets): 5 wavelengths from the maker the amplitude is within
    2 % of the target (measured -0.1 % at dx = lambda / 125), the envelope along the flume is
    flat within 1 % (0.06 %: no standing wave), and the tank's own reflection, by
    least-squares separation over gauges, is at most 0.5 % (0.003 %)."""
    period, a = 4.0, 0.001
    scene, lam = _flume(0.1, period, a)
    sim = ss.Simulation(scene)
    xs = np.linspace(0.5 * lam, 5.5 * lam, 41)
    start = 2 * period + 6 * lam / C + 2 * period  # ramp, transit, settling
    times, eta = _record(sim, xs[:, None], start, 10, period)
    amplitude = _amplitude(times, eta, period) / a
    at_five = amplitude[np.argmin(np.abs(xs - 5 * lam))]
    assert abs(at_five - 1) <= 0.02, at_five
    assert amplitude.max() / amplitude.min() - 1 <= 0.01, amplitude
    middle = (xs > lam) & (xs < 5 * lam)
    split = ss.analysis.separate_waves_ls(eta[:, middle].T, xs[middle], H, dt=period / 40,
                                          band=(0.8 / period, 1.2 / period))
    assert split.reflection <= 0.005, split.reflection
    assert abs(split.incident_amplitude / a - 1) <= 0.02


def test_a_steep_wave_loses_its_first_harmonic_as_the_shallow_water_equations_say():
    """At a / H = 1 % the NSWE steepen a sine within 2 H c / (3 a w) = 133 m (T = 4 s): its
    first harmonic falls as Fubini's 2 J1(s) / s with s = x / 133 m, to 0.954 at 6.5
    wavelengths; the generated wave follows it within 1 % (what a flat envelope cannot be in
    this model; docs/wave-tank.md)."""
    period, a = 4.0, 0.01
    scene, lam = _flume(0.1, period, a, length=7.0)
    sim = ss.Simulation(scene)
    xs = np.array([0.5, 3.5, 6.5]) * lam
    times, eta = _record(sim, xs[:, None], 2 * period + 7 * lam / C + 2 * period, 10, period)
    amplitude = _amplitude(times, eta, period) / a
    breaking = 2 * H * C / (3 * a * 2 * math.pi / period)
    s = xs / breaking
    fubini = 1 - s**2 / 8 + s**4 / 192 - s**6 / 9216  # 2 J1(s) / s
    assert np.all(np.abs(amplitude / fubini - 1) <= 0.01), (amplitude, fubini)


@pytest.mark.slow
@pytest.mark.parametrize("degrees", [45, 60])
def test_a_2d_layer_reflects_a_plane_wave_at_most_1_percent_up_to_60_degrees(degrees):
    """Issue 12: a plane wave one layer width long reflects at most 1 % at every angle of
    incidence up to 60 degrees. The set-up of bench/oblique_reflection.py (a periodic
    channel, T = 4 s, a = 1 mm, dx = L / 25, incident and reflected waves fitted on a grid
    of gauges). The continuum split layer leaves exp(-20 cos(theta)), 7e-7 at 45 and 4.5e-5
    at 60 degrees; the rest is the discrete layer's (docs/wave-tank.md)."""
    sys.path.insert(0, str(ROOT / "bench"))
    from oblique_reflection import measure

    row = measure(degrees, dx=0.5, scale=None)
    assert row["reflection"] <= 0.01
    # The maker's wave arrives at its amplitude (its own error at dx = L/25 is a few %).
    assert abs(row["incident"] - 1) <= 0.05


@pytest.mark.slow
def test_an_oblique_wave_enters_a_2d_basin_at_its_angle_and_amplitude():
    """30 degrees from the maker's normal into a channel periodic in y (its period, two
    wavelengths, fits the wave's): amplitude within 3 % (25 points per wavelength, second
    order: measured -1.6 %, -0.4 % at 50) and the phase of a plane wave in that direction
    within 0.05 rad everywhere."""
    period, a, theta = 4.0, 0.001, math.radians(30.0)
    lam = C * period
    wave = ss.RegularWave(amplitude=a, period=period, direction=theta)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3 * lam, 2 * lam), dx=0.5, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=wave),
                                 "x+": ss.AbsorbingLayer(width=lam),
                                 "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    X, Y = np.meshgrid(np.linspace(0.5, 2.5, 9) * lam, np.linspace(0.2, 1.8, 5) * lam)
    points = np.c_[X.ravel(), Y.ravel()]
    start = 2 * period + 3 * lam / C / math.cos(theta) + 2 * period
    times, eta = _record(sim, points, start, 6, period, per_period=20)
    z = 2 * np.mean(eta * np.exp(2j * math.pi * times / period)[:, None], axis=0)
    assert np.all(np.abs(np.abs(z) / a - 1) <= 0.03), np.abs(z) / a
    k = 2 * math.pi / lam * np.array([math.cos(theta), math.sin(theta)])
    phase = np.angle(z * np.exp(-1j * (points @ k)))
    assert np.ptp(np.angle(np.exp(1j * (phase - phase[0])))) <= 0.05


def test_an_oblique_wave_refracts_up_a_slope_as_snell_and_the_energy_flux_say():
    """The basin of docs/wave-tank.md over a bed (examples/wave_tank.py): a wave at 30
    degrees from a maker over 1 m of water runs up a slope to 0.5 m. Linear refraction
    (Snell's law, constant energy flux a^2 c cos(theta)) sets the wavenumber along x and
    raises the amplitude by 14 %. At dx 0.5 the shallow end has 18 points per wavelength: the
    wavenumber within 3 % (a speed error of O((k h)^2), about 1 %, is amplified by 1 /
    cos^2(theta) along x; measured 1.8 %), the amplitude within 10 % of the theory (second
    order: measured -7 %, and -1.8 % at dx 0.25)."""
    import runpy
    import pathlib

    example = runpy.run_path(str(pathlib.Path(__file__).resolve().parents[1] / "examples" /
                                 "wave_tank.py"))
    _, _, xs, amplitude, gain, kx, kx_theory = example["sloping_basin"](0.5, periods=2)
    assert np.all(np.abs(kx / kx_theory - 1) <= 0.03), kx / kx_theory
    assert np.all(np.abs(amplitude / gain - 1) <= 0.10), amplitude / gain
    assert gain.max() > 1.14


def test_a_maker_runs_for_hundreds_of_periods_without_drift_and_keeps_its_budget():
    """The long run: 200 periods (800 s, 4e4 steps) at 62 points per wavelength; the
    amplitude in the last periods equals that of the first ones (within 0.2 %: nothing grows
    or decays in the layers), and the water budget closes to round-off (volume now =
    volume at t = 0 + what the sinks added)."""
    period, a = 4.0, 0.001
    scene, lam = _flume(0.2, period, a, length=3.0)
    sim = ss.Simulation(scene)
    d = sim.diagnostics()
    total = d["volume"] + d["volume_layers"]
    start = 2 * period + 3 * lam / C + 2 * period
    points = np.array([[1.5 * lam]])
    early = _amplitude(*_record(sim, points, start, 5, period), period)
    late = _amplitude(*_record(sim, points, 195 * period, 5, period), period)
    assert abs(late[0] / early[0] - 1) <= 0.002, (early, late)
    d = sim.diagnostics()
    budget = d["volume"] + d["volume_layers"] - total - d["volume_sink"]
    assert abs(budget) <= 1e-9 * total, d


def test_a_jonswap_sea_has_its_significant_height_and_enters_at_it():
    """32 components (a record of 102 s) hold 4 sqrt(m0) = Hs exactly, on whole multiples of df;
    in a flume the incident Hm0 separated from two gauges over one repeat of the record is
    within 5 % of Hs (the band's highest waves, 10-20 points per wavelength, are smoothed
    by O((k h)^2); measured -1.1 %), and the reflected part under 1 % (0.15 %)."""
    sea = ss.IrregularWave.jonswap(hs=0.004, tp=8.0, components=32, seed=3)
    assert 4 * math.sqrt(np.sum(sea.amplitude**2) / 2) == pytest.approx(0.004, rel=1e-12)
    df = 1.0 / sea.repeat
    assert np.allclose(sea.frequency / df, np.round(sea.frequency / df), atol=1e-9)
    lam = C * 8.0
    scene = ss.Scene(lo=(0.0,), hi=(3 * lam,), dx=0.2, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=sea),
                                 "x+": ss.AbsorbingLayer(width=lam)})
    sim = ss.Simulation(scene)
    points = np.array([[1.2 * lam], [1.2 * lam + 0.2 * lam]])
    start = sea.ramp + 3 * lam / C
    samples = 512
    dt = sea.repeat / samples
    sim.run(until=start)
    eta = []
    for j in range(samples):
        sim.run(until=start + j * dt)
        eta.append(sim.depth_at(points) - H)
    eta = np.array(eta)
    split = ss.analysis.separate_waves(eta[:, 0], eta[:, 1], 0.2 * lam, H, dt=dt)
    assert abs(split.incident_height / 0.004 - 1) <= 0.05, split.incident_height
    assert split.reflection <= 0.01, split.reflection


@pytest.mark.parametrize("make, match", [
    (lambda: _flume(0.5, 1.0, 0.001), "fewer than 10 particle spacings"),
    (lambda: _flume(0.1, 4.0, 1.2), "dry the bed"),
    (lambda: _flume(0.1, 4.0, 0.001, direction=0.3), "only travel along x"),
    (lambda: _flume(0.1, 4.0, 0.001, width=0.04), "generating layer needs at least 6"),
    (lambda: ss.RegularWave(amplitude=0.01, period=4.0, direction=2.0), "point into the domain"),
    (lambda: ss.RegularWave(amplitude=-0.01, period=4.0), "amplitude"),
    (lambda: ss.RegularWave(amplitude=0.01, period=0.0), "period"),
    (lambda: ss.IrregularWave([0.1, 0.2], [0.01]), "same length"),
    (lambda: ss.IrregularWave.jonswap(hs=0.1, tp=8.0, band=(2.0, 1.0)), "band"),
])
def test_waves_the_scene_cannot_carry_are_refused_with_the_fix(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_a_layer_takes_only_a_wave_or_a_callable_as_incident():
    with pytest.raises(TypeError, match="RegularWave"):
        ss.AbsorbingLayer(width=3.0, incident="regular")
    layer = ss.AbsorbingLayer(width=3.0, incident=lambda p, t: (p[:, 0] * 0.0, p * 0.0))
    assert callable(layer.incident)


# --- An incident wave given as a function -------------------------------------------------

def _as_function(wave, origin, calls=None):
    """``wave`` as a callable (points, t) -> (eta, velocity): RegularWave.at with the
    reference point the scene gives a layer at x- (the middle of its inner edge)."""
    def incident(points, t):
        if calls is not None:
            calls.append(len(points))
        return wave.at(points, t, H, origin=origin)
    return incident


def _compare_to_built_in(dim, until, dx, **wave):
    """The same tank with the built-in wave and with it as a function: max |depth|
    difference over the particles / amplitude, the sizes of the calls."""
    period, a = 4.0, 0.001
    lam = C * period
    built_in = ss.RegularWave(amplitude=a, period=period, **wave)
    hi = (3 * lam,) if dim == 1 else (3 * lam, 2 * lam)
    sides = {} if dim == 1 else {"y-": "periodic", "y+": "periodic"}
    origin = [0.0] if dim == 1 else [0.0, lam]
    calls = []
    runs = []
    for incident in (built_in, _as_function(built_in, origin, calls)):
        scene = ss.Scene(lo=(0.0,) * dim, hi=hi, dx=dx, depth=H,
                         boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=incident),
                                     "x+": ss.AbsorbingLayer(width=lam), **sides})
        sim = ss.Simulation(scene)
        sim.run(until=until)
        runs.append(sim.particles())
    assert np.array_equal(runs[0]["position"][:, 0] < 0, runs[1]["position"][:, 0] < 0)
    difference = np.max(np.abs(runs[0]["depth"] - runs[1]["depth"])) / a
    inside = np.abs(runs[0]["depth"] - H).max() / a
    return difference, inside, calls


@pytest.mark.parametrize("dim, until, dx, wave", [
    (1, 30.0, 0.1, {}),
    (2, 16.0, 0.5, {"direction": math.radians(30.0)}),
    (1, 400.0, 0.4, {}),  # the long run: 100 periods
], ids=["1d", "2d-oblique", "1d-100-periods"])
def test_a_wave_given_as_a_function_runs_as_the_built_in_wave(dim, until, dx, wave):
    """A function that returns RegularWave.at's values is the same target as the built-in
    wave (the core evaluates both with one formula; a split layer shares a function's eta by
    its velocity's direction, n_a^2 for a plane wave, equal to the built-in share to
    round-off): the runs agree to round-off, amplified at most linearly over the steps of a
    stable scheme (1e4-1e5 steps of 1e-16: within 1e-9 of the amplitude), and the wave did
    enter (the tank's surface moved by the amplitude's order). The function is called with
    the particles in its layer only."""
    difference, inside, calls = _compare_to_built_in(dim, until, dx, **wave)
    assert inside > 0.5, inside
    assert difference <= 1e-9, difference
    assert calls and min(calls) > 0 and len(set(calls)) >= 1


def _function_scene(function, dim=1):
    lam = C * 4.0
    hi = (3 * lam,) if dim == 1 else (3 * lam, lam)
    return ss.Scene(lo=(0.0,) * dim, hi=hi, dx=0.4 if dim == 1 else 1.0, depth=H,
                    boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=function),
                                "x+": ss.AbsorbingLayer(width=lam)})


@pytest.mark.parametrize("function, match", [
    (lambda p, t: p[:, 0] * 0.0, "pair"),
    (lambda p, t: (np.zeros(len(p) + 1), np.zeros((len(p), 1))), "eta of shape"),
    (lambda p, t: (np.zeros(len(p)), np.zeros((len(p), 3))), "velocity of shape"),
    (lambda p, t: (np.full(len(p), np.nan), np.zeros((len(p), 1))), "non-finite"),
    (lambda p, t: (np.zeros(len(p), complex), np.zeros((len(p), 1))), "real numbers"),
    (lambda p: (np.zeros(len(p)), np.zeros((len(p), 1))), "takes 1 positional argument"),
], ids=["not-a-pair", "eta-shape", "velocity-shape", "nan", "complex", "signature"])
def test_a_function_that_returns_the_wrong_thing_is_refused_up_front(function, match):
    with pytest.raises(ValueError, match=match):
        _function_scene(function)


def test_a_function_that_fails_mid_run_stops_the_run_at_the_last_good_step():
    """The exception is the cause of a ShallowSphError that names the layer and the time; the
    step is undone, so the simulation stays at its last good state and can be saved."""
    def incident(points, t):
        if t > 3.0:
            raise KeyError("no record after 3 s")
        return np.zeros(len(points)), np.zeros((len(points), 2))

    sim = ss.Simulation(_function_scene(incident, dim=2))
    with pytest.raises(ss.ShallowSphError, match=r"boundaries\['x-'\].*t = 3\.") as info:
        sim.run(until=5.0)
    assert isinstance(info.value.__cause__, KeyError)
    assert 2.5 < sim.time <= 3.0
    assert np.all(np.isfinite(sim.particles()["depth"]))


def test_a_run_with_a_function_resumes_from_its_checkpoint_given_its_scene(tmp_path):
    wave = ss.RegularWave(amplitude=0.001, period=4.0)
    scene = _function_scene(_as_function(wave, [0.0]))
    sim = ss.Simulation(scene)
    sim.run(until=5.0)
    sim.save(tmp_path / "c.ssc")
    sim.run(until=9.0)
    with pytest.raises(ss.CheckpointError, match="scene="):
        ss.Simulation.load(tmp_path / "c.ssc")
    again = ss.Simulation.load(tmp_path / "c.ssc", scene=scene)
    again.run(until=9.0)
    assert np.array_equal(again.particles()["depth"], sim.particles()["depth"])
    with pytest.raises(ss.SceneFileError, match="function"):
        scene.to_toml()


def test_a_generating_run_resumes_from_its_checkpoint_bitwise(tmp_path):
    scene, lam = _flume(0.2, 4.0, 0.001, length=2.0)
    sim = ss.Simulation(scene)
    sim.run(until=5.0)
    sim.save(tmp_path / "c.ssc")
    sim.run(until=9.0)
    again = ss.Simulation.load(tmp_path / "c.ssc")
    again.run(until=9.0)
    assert np.array_equal(again.particles()["depth"], sim.particles()["depth"])
    assert again.scene.layers["x-"].incident == scene.layers["x-"].incident


def test_a_steep_oblique_wave_train_drives_no_mean_current_in_the_layers():
    """A layer stands for the sea beyond it: an oblique wave train it absorbs must not leave
    its momentum there as a current. A 2 cm wave (a / H = 0.02) at 30 degrees across a
    channel periodic in y (the tank of bench/tank_long_run.py at dx = L/12.5): the particles'
    mean along-channel velocity in each layer, over the 41st and the 81st period, within
    5 Stokes drifts, 5 (a^2 c / 2 H^2) sin(theta) = 1.6 mm/s (a particle's mean velocity is
    Lagrangian). Without the layers' drift sink (drift=0) the absorbing layer's grew
    linearly, to 4.7 mm/s by the 40th period: the along-layer momentum the split layer
    keeps."""
    a, period, theta = 0.02, 4.0, math.radians(30.0)
    lam = C * period
    ly = lam / math.sin(theta)
    wave = ss.RegularWave(amplitude=a, period=period, direction=theta)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3 * lam, ly), dx=1.0, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=wave),
                                 "x+": ss.AbsorbingLayer(width=lam),
                                 "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    stokes = a**2 * C / (2 * H**2) * math.sin(theta)
    for start in (41, 81):
        means = []
        for j in range(20):  # over one period
            sim.run(until=(start + j / 20) * period)
            p = sim.particles()
            x, vy = p["position"][:, 0], p["velocity"][:, 1]
            means.append([vy[x < 0].mean(), vy[x > 3 * lam].mean()])
        assert np.all(np.abs(np.mean(means, axis=0)) <= 5 * stokes), (start, np.mean(means, 0))


@pytest.mark.slow
def test_a_steep_wave_train_runs_for_two_minutes_through_a_flume():
    """A regular wave a = 5 cm, T = 3 s on 0.5 m (a/H = 0.1, a laboratory wave) from a maker
    one wavelength wide into an absorbing end of the same width, 1D, dx = 0.02 (L / 330): the
    run goes on for 40 periods, and the wave one wavelength from the maker keeps its
    amplitude (half its height) within issue 12's 2 %. The maker relaxes to a linear wave
    with no mean current out to its outer wall, so its particles leave it with the wave's
    Stokes drift, c a^2 / (2 H^2) = 1.1 cm/s here: before the layers refilled by splitting
    (``layer_split_spacing``) the maker emptied and the run stopped at 63 s (19-23 s with a
    1:10 beach at the far end)."""
    wave = ss.RegularWave(amplitude=0.05, period=3.0)
    length = 3.0 * math.sqrt(9.81 * 0.5)
    scene = ss.Scene(lo=(0.0,), hi=(2 * length,), dx=0.02, depth=0.5,
                     boundaries={"x-": ss.AbsorbingLayer(width=length, incident=wave),
                                 "x+": ss.AbsorbingLayer(width=length)})
    sim = ss.Simulation(scene)
    sim.run(until=117.0)
    gauge = np.array([[length]])
    eta = []
    for t in np.linspace(117.0, 120.0, 31)[1:]:
        sim.run(until=float(t))
        eta.append(sim.depth_at(gauge)[0] - 0.5)
    amplitude = 0.5 * (max(eta) - min(eta))
    assert abs(amplitude / 0.05 - 1.0) <= 0.02, amplitude
