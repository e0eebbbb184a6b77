"""The wave tank of docs/wave-tank.md (issue 12): a generating layer in a flume and in a 2D
basin, measured against the target wave, with the figures of the page.

    python examples/wave_tank.py            # the page's figures and numbers (about 4 minutes)
    python examples/wave_tank.py --quick    # coarse and short, for the tests

1. The flume of examples/wave_flume_1d.toml (a regular wave, a = 1 mm, T = 4 s, from a
   maker one wavelength wide, an absorbing end): the first-harmonic amplitude along the
   flume, and the tank's own reflection by least squares over the gauges; the same flume
   at a = 1 cm, where the shallow-water equations steepen the wave (Fubini's solution).
2. A 2D basin, periodic in y, with the wave entering at 30 degrees and refracting up a
   slope: the surface, its amplitude and wavenumber against linear refraction.
3. The flume sending the wave at a 1:20 plane beach: the beach's reflection (linear theory:
   total, for a wave this far from breaking) and the runup against the linear standing wave
   on a plane beach joined to a flat bottom (Keller & Keller 1964).
"""

import argparse
import math
import pathlib

import numpy as np

import shallowsph as ss
from shallowsph import plot

HERE = pathlib.Path(__file__).resolve().parent
G, H = 9.81, 1.0
C = math.sqrt(G * H)


def first_harmonic(sim, points, start, periods, period, per_period=40):
    """Complex first-harmonic amplitude of eta (the surface above the still level H) at
    ``points`` over whole periods, and the record (times, eta)."""
    sim.run(until=start)
    times, eta = [], []
    for j in range(periods * per_period):
        sim.run(until=start + j * period / per_period)
        times.append(sim.time)
        eta.append(sim.surface_at(points) - H)
    times, eta = np.array(times), np.array(eta)
    return 2 * np.mean(eta * np.exp(2j * math.pi * times / period)[:, None], axis=0), eta


def flume(quick, plt):
    sf = ss.scenefile.load(HERE / "wave_flume_1d.toml",
                           overrides={"scene.dx": 0.2} if quick else None)
    wave = sf.scene.layers["x-"].incident
    period, lam = wave.period, C * wave.period
    xs = np.linspace(0.5 * lam, 5.5 * lam, 41)
    start = wave.ramp + sf.scene.hi[0] / C + 2 * period
    fig, ax = plt.subplots(figsize=(7, 3.6))
    out = {}
    for a in (0.001, 0.01):
        overrides = {"scene.boundaries.x-.incident.amplitude": a}
        if quick:
            overrides["scene.dx"] = 0.2
        sim = ss.scenefile.load(HERE / "wave_flume_1d.toml", overrides=overrides).make_simulation()
        z, eta = first_harmonic(sim, xs[:, None], start, 2 if quick else 10, period)
        amplitude = np.abs(z) / a
        ax.plot(xs / lam, amplitude, ".-", label=f"a / H = {a / H:g}")
        if a == 0.001:
            middle = (xs > lam) & (xs < 5 * lam)
            split = ss.analysis.separate_waves_ls(eta[:, middle].T, xs[middle], H,
                                                  dt=period / 40,
                                                  band=(0.8 / period, 1.2 / period))
            out.update({"amplitude at 5 wavelengths - 1": amplitude[np.argmin(np.abs(xs - 5 * lam))] - 1,
                        "envelope max / min - 1": amplitude.max() / amplitude.min() - 1,
                        "reflection": split.reflection})
        else:
            s = xs / (2 * H * C / (3 * a * 2 * math.pi / period))
            fubini = 1 - s**2 / 8 + s**4 / 192 - s**6 / 9216
            ax.plot(xs / lam, fubini, "k--", lw=0.8, label="Fubini 2 J1(s)/s (NSWE steepening)")
            out["steep wave / Fubini - 1 (max)"] = float(np.max(np.abs(amplitude / fubini - 1)))
    ax.set(xlabel="distance from the maker / wavelength", ylabel="first harmonic / target",
           title=f"Flume: regular wave T = {period:g} s from a maker one wavelength wide")
    ax.legend(fontsize=8)
    return fig, out


def refraction_theory(x, bed, theta0, period):
    """Linear long-wave refraction over straight depth contours (depth H - bed(x)): Snell's
    law keeps k_y = k0 sin(theta0), so sin(theta) = sin(theta0) c / c0; the energy flux
    a^2 c cos(theta) is constant, so a / a0 = sqrt(c0 cos(theta0) / (c cos(theta))).
    Returns a / a0 and the wavenumber along x."""
    c = np.sqrt(G * (H - bed(np.c_[x, np.zeros_like(x)])))
    sin = math.sin(theta0) * c / C
    cos = np.sqrt(1 - sin**2)
    w = 2 * math.pi / period
    return np.sqrt(C * math.cos(theta0) / (c * cos)), w / c * cos


def sloping_basin(dx, periods=4):
    """A 2D basin, periodic in y (two wavelengths, which fit the wave's k_y), with a wave
    entering at 30 degrees from a maker at x- over 1 m of water, refracting up a slope to
    0.5 m (from 1 to 2.5 wavelengths) towards an absorbing layer at x+. Returns the scene,
    the simulation at the end, the gauges' x, the measured and theory's a / a0 and k_x."""
    period, theta = 4.0, math.radians(30.0)
    lam = C * period
    bed = lambda p: 0.5 * np.clip((p[:, 0] - lam) / (1.5 * lam), 0.0, 1.0)  # noqa: E731
    wave = ss.RegularWave(amplitude=0.001, period=period, direction=theta)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3 * lam, 2 * lam), dx=dx, bed=bed, level=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=wave),
                                 "x+": ss.AbsorbingLayer(width=lam),
                                 "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    xs = np.linspace(0.2, 2.9, 28) * lam
    ys = (np.arange(8) + 0.5) / 8 * 2 * lam
    points = np.array([[x, y] for y in ys for x in xs])
    # The ramp, the crossing at c cos(theta) >= 0.75 c, settling.
    start = wave.ramp + 3 * lam / (0.75 * C) + 2 * period
    z, _ = first_harmonic(sim, points, start, periods, period, per_period=20)
    # The incident y-mode, exp(i k_y y) (its sign follows the convention of z).
    ky = 2 * math.pi / lam * math.sin(theta)
    modes = [np.mean(z.reshape(len(ys), len(xs)) * np.exp(s * 1j * ky * ys)[:, None], axis=0)
             for s in (1, -1)]
    zx = max(modes, key=np.linalg.norm)
    kx = np.abs(np.gradient(np.unwrap(np.angle(zx)), xs))
    gain, kx_theory = refraction_theory(xs, bed, theta, period)
    return scene, sim, xs, np.abs(zx) / 0.001, gain, kx, kx_theory


def basin(quick, plt):
    scene, sim, xs, amplitude, gain, kx, kx_theory = sloping_basin(1.0 if quick else 0.25,
                                                                    1 if quick else 4)
    lam = C * 4.0
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 6.4), height_ratios=[3, 2])
    p = sim.particles()
    inside = ~p["in_layer"]
    sc = ax.scatter(p["position"][inside, 0], p["position"][inside, 1],
                    c=p["depth"][inside] + p["bed"][inside] - H, s=2, cmap="RdBu_r",
                    vmin=-1.3e-3, vmax=1.3e-3)
    fig.colorbar(sc, ax=ax, label="eta [m]")
    ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]",
           title=f"2D basin: 30 degrees, refracting up a slope (1 to 0.5 m), "
                 f"t = {sim.time:.0f} s")
    bx.plot(xs / lam, amplitude, ".-", label="SPH: first harmonic / target")
    bx.plot(xs / lam, gain, "k--", lw=0.8, label="linear refraction (Snell, energy flux)")
    bx.plot(xs / lam, kx / kx_theory, ".-", label="SPH k_x / Snell's k_x")
    bx.set(xlabel="x / deep-water wavelength", ylabel="ratio")
    bx.legend(fontsize=8)
    shallow = xs > 2.5 * lam
    return fig, {"shallow amplitude / theory - 1":
                 float(np.mean(amplitude[shallow] / gain[shallow]) - 1),
                 "k_x / Snell - 1 (max)": float(np.max(np.abs(kx / kx_theory - 1)))}


def bessel(n, x):
    """J_n(x) by Bessel's integral (1/pi) int_0^pi cos(n tau - x sin tau) d tau (trapezoid
    on a periodic integrand: exact to round-off with 4000 points for x < 100)."""
    tau = np.linspace(0.0, math.pi, 4001)
    f = np.cos(n * tau - np.multiply.outer(np.atleast_1d(x), np.sin(tau)))
    return (f[..., 1:-1].sum(-1) + 0.5 * (f[..., 0] + f[..., -1])) / 4000


def beach(quick, plt, period=8.0, a=0.002, dx=None):
    """A regular wave (T = 8 s, a = 2 mm) from a maker over 3 wavelengths of flat bottom, 1 m
    deep, onto a 1:20 plane beach (toe at x = 0, still shoreline at x = 20 m). It does not
    break: Carrier & Greenspan's w^2 R / (g s^2) = 0.4 < 1 at the linear runup R = 8 a."""
    slope = 1.0 / 20.0
    lam, toe = C * period, H / slope
    wave = ss.RegularWave(amplitude=a, period=period)
    dx = dx or (0.2 if quick else 0.05)
    scene = ss.Scene(lo=(-3 * lam,), hi=(toe + 2.0,), dx=dx,
                     bed=lambda p: np.maximum(0.0, p[:, 0] * slope), level=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=lam, incident=wave),
                                 "x+": "wall"})
    sim = ss.Simulation(scene)
    # The ramp, there and back (flat part at c, the slope's travel time 2 L / sqrt(g d)),
    # settling.
    start = wave.ramp + 2 * (3 * lam / C + 2 * toe / C) + 2 * period
    xs = np.linspace(-2.5 * lam, -0.5 * lam, 16)
    along = np.linspace(-3 * lam, toe, 400)
    sim.run(until=start)
    per_period, periods = 40, (2 if quick else 10)
    eta, envelope_hi, envelope_lo, runup = [], np.full(len(along), -np.inf), np.full(len(along), np.inf), -np.inf
    for j in range(periods * per_period):
        sim.run(until=start + j * period / per_period)
        eta.append(sim.surface_at(xs[:, None]) - H)
        surface = sim.surface_at(along[:, None]) - H
        envelope_hi = np.fmax(envelope_hi, surface)
        envelope_lo = np.fmin(envelope_lo, surface)
        p = sim.particles()
        runup = max(runup, float(p["bed"][np.argmax(p["position"][:, 0])]) - H)
    split = ss.analysis.separate_waves_ls(np.array(eta).T, xs, H, dt=period / per_period,
                                          band=(0.8 / period, 1.2 / period))
    a_i = split.incident_amplitude
    two_kl = 2 * (2 * math.pi / lam) * toe
    j0, j1 = bessel(0, two_kl)[0], bessel(1, two_kl)[0]
    amplification = 2 / math.sqrt(j0**2 + j1**2)
    # Linear theory's envelope: on the slope |R J0(2 w sqrt(X / (g s)))| (X from the still
    # shoreline); offshore the standing wave of the incident and its total reflection.
    w = 2 * math.pi / period
    on_slope = along >= 0
    theory = np.empty(len(along))
    theory[on_slope] = amplification * a_i * np.abs(
        bessel(0, 2 * w * np.sqrt((toe - along[on_slope]) / (G * slope))))
    # Matching at the toe: eta = A cos(k x) + B sin(k x) offshore with A = R J0(2kL) and
    # B = R J1(2kL) (continuity of eta and of d eta / dx, the flux, at x = 0).
    k = w / C
    theory[~on_slope] = amplification * a_i * np.abs(j0 * np.cos(k * along[~on_slope])
                                                     + j1 * np.sin(k * along[~on_slope]))
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(along, 0.5 * (envelope_hi - envelope_lo) / a_i, label="SPH: (max - min) / 2")
    ax.plot(along, theory / a_i, "k--", lw=0.8, label="linear theory (Keller & Keller 1964)")
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set(xlabel="x [m] (beach toe at 0, still shoreline at 20 m)",
           ylabel="surface amplitude / incident",
           title="Flume onto a 1:20 beach: the standing wave and its runup")
    ax.legend(fontsize=8)
    return fig, {"beach reflection": split.reflection,
                 "incident / target - 1": a_i / a - 1,
                 "runup / incident": runup / a_i,
                 "linear runup / incident": amplification,
                 "runup / linear - 1": runup / (amplification * a_i) - 1}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--outdir", type=pathlib.Path, default=HERE.parent / "docs" / "figures")
    args = parser.parse_args(argv)
    plt = plot._plt()
    args.outdir.mkdir(parents=True, exist_ok=True)
    for name, case in (("flume", flume), ("basin", basin), ("beach", beach)):
        fig, figures = case(args.quick, plt)
        fig.tight_layout()
        path = args.outdir / f"wave_tank_{name}.png"
        plot.save(fig, path)
        plt.close(fig)
        print(f"{name:6s} " + ", ".join(f"{k} = {v:.3g}" for k, v in figures.items()) + f"  -> {path}")


if __name__ == "__main__":
    main()
