"""Reflection of a plane wave from a 2D absorbing layer against its angle of incidence
(issue 12: at most 1 % up to 60 degrees and 3 % at 75, layers one wavelength wide).

    python bench/oblique_reflection.py                        # the default layer, dx = 0.5 m
    python bench/oblique_reflection.py --tangential 0          # the pure split layer
    python bench/oblique_reflection.py --scales 20             # sigma_max = 20 c / L
    python bench/oblique_reflection.py --length 6              # the baseline (no reflection)
    python bench/oblique_reflection.py --dx 0.25 --angles 45 60   # resolution
    python bench/oblique_reflection.py --reference              # also R against a reference run

A channel periodic in y, its period Ly = lambda / sin(theta) (one crest across, lambda for
normal incidence), 3 wavelengths of still water 1 m deep between a generating layer at x-
(a RegularWave at theta from its normal, T = 4 s, a = 1 mm: linear) and the absorbing layer
under test at x+, both one wavelength wide. Once the reflected wave is back across the
gauges and steady (the wave crosses in x at c cos(theta)), the surface is recorded on a grid
of 21 x 8 gauges for 6 periods. Its complex amplitude at the wave's frequency is fitted by
least squares with the plane waves the periodic channel holds at that frequency: the
incident (k cos, k sin), its specular reflection (-k cos, k sin), their mirror images in y,
and the y-uniform pair (+-k, 0) that a maker's error along y would send. R is the reflected
/ incident amplitude; "other" is the largest of the other waves / incident, "resid" the
part of the field no plane wave of the set explains.

The continuum split layer (Berenger) is matched at every angle, but its damping along x is
exp(-cos(theta) / c int sigma) each way: R = exp(-2 cos(theta) / c int sigma) with a wall
behind, exp(-10 cos(theta)) for the absorbing default (10 c / L, linear). Printed beside.

Writes docs/data/oblique_reflection.json (merged by dx and scale) and prints a table.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import time
from pathlib import Path

import numpy as np

import shallowsph as ss

ROOT = Path(__file__).resolve().parents[1]
G, H, PERIOD, A = 9.81, 1.0, 4.0, 0.001
C = math.sqrt(G * H)
LAM = C * PERIOD


def separate_plane_waves(z: np.ndarray, xs: np.ndarray, ys: np.ndarray, ly: float) -> dict:
    """Incident and reflected plane waves in the complex amplitudes ``z`` (len(ys), len(xs))
    of one frequency on a grid over one period ``ly`` of a channel periodic in y.

    The y-mode of the incident wave (+-1: one crest across) is projected out exactly (the
    ys span the period uniformly); the others' largest share is ``others``. Along x that mode
    is A r^n + B r^-n on the uniform xs (a wave each way with the same, possibly damped,
    wavenumber), so z_{n+1} + z_{n-1} = 2 cos(kx dx) z_n: Prony's fit gives the numerical
    kx, then A and B by least squares. Fitting kx matters at grazing angles: with k_y fixed
    by the channel, a dispersion error eps of the wave speed changes kx by eps / cos^2(theta)
    (7 % at 75 degrees for eps = 0.5 %), which a fit at the exact kx reads as a reflection.
    R = |B| / |A| at the gauges' middle; ``residual`` is what the two waves leave unexplained.
    """
    phases = np.exp(-2j * math.pi * np.outer([1, -1, 0], ys) / ly)
    modes = phases @ z / len(ys)  # (3, len(xs)): y-modes +1, -1, 0
    m = int(np.argmax(np.linalg.norm(modes, axis=1)))
    zx = modes[m]
    others = float(np.max(np.delete(np.linalg.norm(modes, axis=1), m)) / np.linalg.norm(zx))
    cos_kdx = np.vdot(zx[1:-1], zx[2:] + zx[:-2]) / (2 * np.vdot(zx[1:-1], zx[1:-1]))
    r = cos_kdx + np.sqrt(cos_kdx**2 - 1)
    n = np.arange(len(xs))
    basis = np.c_[r**n, r ** (-n)]
    (a, b), *_ = np.linalg.lstsq(basis, zx, rcond=None)
    middle = 0.5 * (len(xs) - 1)
    incident, reflected = abs(a * r**middle), abs(b * r ** (-middle))
    if reflected > incident:
        incident, reflected = reflected, incident
    residual = float(np.linalg.norm(basis @ np.array([a, b]) - zx) / np.linalg.norm(zx))
    kx = abs(np.angle(r)) / (xs[1] - xs[0])
    return dict(incident=float(incident), reflection=float(reflected / incident),
                others=others, residual=residual, kx=float(kx))


#: What rows written before a key existed measured.
DEFAULTS = {"width": 1.0, "drift": 0.0, "drift_time": 10.0}


def record(theta_deg: float, dx: float, form: dict, x_layer: dict, length: float,
           per_period: int, periods: int) -> tuple:
    """The surface's complex amplitude at the wave's frequency on the gauges of a tank
    ``length`` wavelengths long (layers' settings ``form``, the x+ layer's own ``x_layer``),
    recorded over ``periods`` periods once the reflected wave is back and steady:
    (z, xs, ys, ly, scene, until, wall)."""
    theta = math.radians(theta_deg)
    ly = LAM if theta_deg == 0 else LAM / math.sin(theta)
    wave = ss.RegularWave(amplitude=A, period=PERIOD, direction=theta)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(length * LAM, ly), dx=dx, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=LAM, incident=wave, **form),
                                 "x+": ss.AbsorbingLayer(**x_layer, **form),
                                 "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    xs = np.linspace(0.5, 2.5, 21) * LAM
    ys = (np.arange(8) + 0.5) / 8 * ly
    points = np.array([[x, y] for y in ys for x in xs])
    cx = C * math.cos(theta)
    start = 2 * PERIOD + 5.5 * LAM / cx + 2 * PERIOD  # ramp, there and back, settling
    wall = time.perf_counter()
    sim.run(until=start)
    dt = PERIOD / per_period
    times, eta = [], []
    for j in range(periods * per_period):
        sim.run(until=start + j * dt)
        times.append(sim.time)
        eta.append(sim.depth_at(points) - H)
    wall = time.perf_counter() - wall
    z = 2 * np.mean(np.array(eta) * np.exp(2j * math.pi * np.array(times) / PERIOD)[:, None],
                    axis=0).reshape(len(ys), len(xs))
    return z, xs, ys, ly, scene, start + periods * PERIOD, wall


def reference_length(theta_deg: float) -> float:
    """A tank long enough [wavelengths] that nothing its x+ layer reflects reaches the gauges
    (x <= 2.5 L) before the record ends: back at 2 T + (2 l - 2.5) L / c_x, against the
    record's end 10 T + 5.5 L / c_x, so l > 4 + 4 cos(theta); one more for margin."""
    return math.ceil(2 * (5 + 4 * math.cos(math.radians(theta_deg)))) / 2


def reflected_against(z: np.ndarray, z_ref: np.ndarray, xs, ys, ly) -> float:
    """The layer's reflection as what differs from the reference run (the paper's
    "infinity" run: the same maker, tank and gauges, no layer within reach): the incident's
    y-mode of z - z_ref, fitted along x with the reference's numerical wavenumber as a wave
    each way; R = the one going back (-x) over the reference's incident, at the gauges'
    middle. The maker's and the fit's own floor cancel."""
    phases = np.exp(-2j * math.pi * np.outer([1, -1, 0], ys) / ly)
    modes, ref_modes = phases @ (z - z_ref) / len(ys), phases @ z_ref / len(ys)
    m = int(np.argmax(np.linalg.norm(ref_modes, axis=1)))
    zx, dx_ = ref_modes[m], modes[m]
    cos_kdx = np.vdot(zx[1:-1], zx[2:] + zx[:-2]) / (2 * np.vdot(zx[1:-1], zx[1:-1]))
    r = cos_kdx + np.sqrt(cos_kdx**2 - 1)
    n = np.arange(len(xs))
    basis = np.c_[r**n, r ** (-n)]
    middle = 0.5 * (len(xs) - 1)
    scale = np.array([r**middle, r ** (-middle)])
    incident = np.abs(np.linalg.lstsq(basis, zx, rcond=None)[0] * scale)
    difference = np.abs(np.linalg.lstsq(basis, dx_, rcond=None)[0] * scale)
    k = int(np.argmax(incident))  # which of the pair is the incident wave
    incident, reflected = incident[k], difference[1 - k]
    return float(reflected / incident)


def measure(theta_deg: float, dx: float, scale, tangential=None, split=True, order=1.0,
            length: float = 3.0, per_period: int = 20, periods: int = 6,
            width: float = 1.0, drift=None, drift_time=None, reference: bool = False) -> dict:
    """R at ``theta_deg`` for the x+ layer ``width`` wavelengths wide with sigma_max =
    ``scale`` c / L (None: default), the layers' ``tangential`` share (None: default) and
    ``split`` form, and their ``drift`` sink (None: default). With ``reference``, also R
    against a reference run ([`reflected_against`], ``reflection_vs_reference``)."""
    theta = math.radians(theta_deg)
    sigma = None if scale is None else scale * C / (width * LAM)
    form = dict(split=split) if tangential is None else dict(split=split, tangential=tangential)
    if drift is not None:
        form["drift"] = drift
    if drift_time is not None:
        form["drift_time"] = drift_time
    x_layer = dict(width=width * LAM, sigma_max=sigma, order=order)
    z, xs, ys, ly, scene, until, wall = record(theta_deg, dx, form, x_layer, length,
                                               per_period, periods)
    fit = separate_plane_waves(z, xs, ys, ly)
    layer = scene.layers["x+"]
    continuum = layer.continuum_reflection(G, H, dim=2) ** math.cos(theta)
    row = dict(theta=theta_deg, dx=dx, scale=scale, tangential=layer.tangential,
               filter=layer.filter, drift=layer.drift,
               drift_time=layer.drift_time, width=width,
               layer_share=scene.layer_counts[0][1] / scene.box_counts[0],
               split=layer.split, order=order, length=length, reflection=fit["reflection"],
               incident=fit["incident"] / A, others=fit["others"], residual=fit["residual"],
               kx_error=fit["kx"] / (2 * math.pi / LAM * math.cos(theta)) - 1,
               continuum=continuum, particles=scene.n_particles, until=until, wall=wall)
    if reference:
        ref_length = max(reference_length(theta_deg), length + 2.0)
        z_ref, *_, ref_wall = record(theta_deg, dx, form, x_layer, ref_length, per_period,
                                     periods)
        row.update(reflection_vs_reference=reflected_against(z, z_ref, xs, ys, ly),
                   reference_length=ref_length, wall=wall + ref_wall)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dx", type=float, default=0.5, help="particle spacing [m] (L / 25)")
    parser.add_argument("--angles", type=float, nargs="+", default=[0, 15, 30, 45, 60, 75])
    parser.add_argument("--scales", type=float, nargs="+", default=None,
                        help="sigma_max of the x+ layer in c / L (default: its default)")
    parser.add_argument("--tangential", type=float, nargs="+", default=[None],
                        help="the layers' tangential share (default: its default)")
    parser.add_argument("--orders", type=float, nargs="+", default=[1.0],
                        help="the x+ layer's polynomial order (default linear)")
    parser.add_argument("--length", type=float, default=3.0,
                        help="the tank's length in wavelengths; 6 keeps the x+ layer's "
                             "reflection out of the record (a baseline of the maker and the fit)")
    parser.add_argument("--widths", type=float, nargs="+", default=[1.0],
                        help="the absorbing layer's width [wavelengths]")
    parser.add_argument("--drift", type=float, nargs="+", default=[None],
                        help="the layers' drift sink share (default: its default)")
    parser.add_argument("--drift-time", type=float, nargs="+", default=[None],
                        help="the drift sink's low-pass time [layer crossings] (default: its "
                             "default)")
    parser.add_argument("--reference", action="store_true",
                        help="also measure R against a reference run in a tank long enough "
                             "that the x+ layer's reflection does not reach the gauges (the "
                             "maker's and the fit's floor cancel; twice the time or more)")
    parser.add_argument("--unsplit", action="store_true", help="unsplit layers (sponges)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "data" /
                        "oblique_reflection.json")
    args = parser.parse_args()
    scales = args.scales or [None]
    rows = []
    print(f"{'width':>5} {'share':>5} {'theta':>6} {'sigma c/L':>9} {'tang':>5} {'drift':>5} {'tau':>4} {'ord':>3} {'R %':>8} {'other %':>8} {'resid %':>8} "
          f"{'continuum %':>11} {'kx err %':>8} {'a_I/a':>7} {'N':>7} {'wall s':>7} {'R vs ref %':>10}")
    for width, scale, tangential, drift, drift_time, order, theta in itertools.product(
            args.widths, scales, args.tangential, args.drift, args.drift_time, args.orders,
            args.angles):
        r = measure(theta, args.dx, scale, tangential, not args.unsplit, order, args.length,
                    width=width, drift=drift, drift_time=drift_time,
                    reference=args.reference)
        rows.append(r)
        print(f"{width:5g} {r['layer_share']:5.2f} {theta:6.0f} {('default' if scale is None else f'{scale:g}'):>9} "
              f"{r['tangential']:5.2f} {r['drift']:5.2f} {r['drift_time']:4g} {order:3g} {100 * r['reflection']:8.3f} {100 * r['others']:8.3f} {100 * r['residual']:8.3f} "
              f"{100 * r['continuum']:11.4f} {100 * r['kx_error']:8.3f} {r['incident']:7.4f} {r['particles']:7d} "
              f"{r['wall']:7.1f} "
              + (f"{100 * r['reflection_vs_reference']:10.3f}" if args.reference else ""),
              flush=True)
    old = json.loads(args.out.read_text()) if args.out.exists() else {"rows": []}
    keep = [r for r in old["rows"]
            if not any(all(r.get(key, DEFAULTS.get(key)) == n[key]
                           for key in ("dx", "scale", "theta", "order", "length", "tangential",
                                       "split", "filter", "width", "drift", "drift_time"))
                       for n in rows)]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"command": "python bench/oblique_reflection.py",
                                    "rows": keep + rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
