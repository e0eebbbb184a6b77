"""Reflection of a plane wave from a 2D absorbing layer against its angle of incidence
(issue 12: at most 1 % up to 60 degrees and 3 % at 75, layers one wavelength wide).

    python bench/oblique_reflection.py                       # the default layer, dx = L / 50
    python bench/oblique_reflection.py --dx 0.5 --scales 10 20 40   # sigma_max = s c / L

A channel periodic in y, its period Ly = lambda / sin(theta) (one crest across, lambda for
normal incidence), 3 wavelengths of still water 1 m deep between a generating layer at x-
(a RegularWave at theta from its normal, T = 4 s, a = 1 mm: linear) and the absorbing layer
under test at x+, both one wavelength wide. Once the reflected wave is back across the
gauges and steady (the wave crosses in x at c cos(theta)), the surface is recorded at 21
gauges along x on 3 lines in y for 6 periods. Incident and reflected waves share the
wavenumber along y, so along x they are a pair of waves of wavenumber k cos(theta):
Mansard & Funke's least squares (ss.analysis.separate_waves_ls) on the gauges' positions
x cos(theta) separates them; R is the reflected / incident amplitude at the wave's frequency,
the median over the three lines (their spread is printed).

The continuum split layer (Berenger) is matched at every angle, but its damping along x is
exp(-cos(theta) / c int sigma) each way: R = exp(-2 cos(theta) / c int sigma) with a wall
behind, exp(-10 cos(theta)) for the absorbing default (10 c / L, linear). Printed beside.

Writes docs/data/oblique_reflection.json (merged by dx and scale) and prints a table.
"""

from __future__ import annotations

import argparse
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


def measure(theta_deg: float, dx: float, scale, per_period: int = 20, periods: int = 6) -> dict:
    """R at ``theta_deg`` for the x+ layer with sigma_max = ``scale`` c / L (None: default)."""
    theta = math.radians(theta_deg)
    ly = LAM if theta_deg == 0 else LAM / math.sin(theta)
    wave = ss.RegularWave(amplitude=A, period=PERIOD, direction=theta)
    sigma = None if scale is None else scale * C / LAM
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3 * LAM, ly), dx=dx, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=LAM, incident=wave),
                                 "x+": ss.AbsorbingLayer(width=LAM, sigma_max=sigma),
                                 "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    xs = np.linspace(0.5, 2.5, 21) * LAM
    ys = np.array([0.2, 0.5, 0.8]) * ly
    points = np.array([[x, y] for y in ys for x in xs])
    cx = C * math.cos(theta)
    start = 2 * PERIOD + 5.5 * LAM / cx + 2 * PERIOD  # ramp, there and back, settling
    wall = time.perf_counter()
    sim.run(until=start)
    dt = PERIOD / per_period
    eta = []
    for j in range(periods * per_period):
        sim.run(until=start + j * dt)
        eta.append(sim.depth_at(points) - H)
    wall = time.perf_counter() - wall
    eta = np.array(eta).T.reshape(len(ys), len(xs), -1)
    band = (0.8 / PERIOD, 1.2 / PERIOD)
    rs, incident = [], []
    for line in eta:
        split = ss.analysis.separate_waves_ls(line, xs * math.cos(theta), H, dt=dt, band=band)
        rs.append(split.reflection)
        incident.append(split.incident_amplitude / A)
    layer = scene.layers["x+"]
    continuum = layer.continuum_reflection(G, H) ** math.cos(theta)
    return dict(theta=theta_deg, dx=dx, scale=scale, reflection=float(np.median(rs)),
                spread=float(np.ptp(rs)), incident=float(np.median(incident)),
                continuum=continuum, particles=scene.n_particles, until=start + periods * PERIOD,
                wall=wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dx", type=float, default=LAM / 50)
    parser.add_argument("--angles", type=float, nargs="+", default=[0, 15, 30, 45, 60, 75])
    parser.add_argument("--scales", type=float, nargs="+", default=None,
                        help="sigma_max of the x+ layer in c / L (default: its default)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "data" /
                        "oblique_reflection.json")
    args = parser.parse_args()
    scales = args.scales or [None]
    rows = []
    print(f"{'theta':>6} {'sigma c/L':>9} {'R %':>8} {'spread %':>9} {'continuum %':>11} "
          f"{'a_I/a':>7} {'N':>7} {'wall s':>7}")
    for scale in scales:
        for theta in args.angles:
            r = measure(theta, args.dx, scale)
            rows.append(r)
            print(f"{theta:6.0f} {('default' if scale is None else f'{scale:g}'):>9} "
                  f"{100 * r['reflection']:8.3f} {100 * r['spread']:9.3f} "
                  f"{100 * r['continuum']:11.4f} {r['incident']:7.4f} {r['particles']:7d} "
                  f"{r['wall']:7.1f}", flush=True)
    old = json.loads(args.out.read_text()) if args.out.exists() else {"rows": []}
    keep = [r for r in old["rows"]
            if not any(r["dx"] == n["dx"] and r["scale"] == n["scale"] and r["theta"] == n["theta"]
                       for n in rows)]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"command": "python bench/oblique_reflection.py",
                                    "rows": keep + rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
