"""The wave tank against its layers' width (issue 12: refuse a layer too narrow for the wave).

    python bench/flume_width.py                 # widths 0.05 ... 1 wavelength, T = 4 and 8 s

The flat 1D flume of tests/test_wave_tank.py (1 m deep, a = 1 mm, 4 wavelengths between a
generating layer at x- and an absorbing one at x+, both of the same width, dx = 0.1 m):
after the wave filled the flume and settled, 16 gauges over the middle 2 wavelengths for
8 periods give, by least squares (ss.analysis.separate_waves_ls), the generated amplitude
and the tank's own reflection. Prints a table and writes docs/data/flume_width.json.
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
G, H, A = 9.81, 1.0, 0.001
C = math.sqrt(G * H)


def measure(width: float, period: float, dx: float) -> dict:
    lam = C * period
    wave = ss.RegularWave(amplitude=A, period=period)
    scene = ss.Scene(lo=(0.0,), hi=(4 * lam,), dx=dx, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=width * lam, incident=wave),
                                 "x+": ss.AbsorbingLayer(width=width * lam)})
    sim = ss.Simulation(scene)
    xs = np.linspace(1.0, 3.0, 16) * lam
    start = wave.ramp + 3 * 4 * lam / C + 2 * period  # there, back and there again
    per_period, periods = 40, 8
    wall = time.perf_counter()
    sim.run(until=start)
    eta = []
    for j in range(periods * per_period):
        sim.run(until=start + j * period / per_period)
        eta.append(sim.depth_at(xs[:, None]) - H)
    wall = time.perf_counter() - wall
    split = ss.analysis.separate_waves_ls(np.array(eta).T, xs, H, dt=period / per_period,
                                          band=(0.8 / period, 1.2 / period))
    return dict(width=width, period=period, dx=dx, reflection=split.reflection,
                incident=split.incident_amplitude / A, wall=wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--widths", type=float, nargs="+",
                        default=[0.05, 0.1, 0.2, 0.3, 0.5, 1.0])
    parser.add_argument("--periods", type=float, nargs="+", default=[4.0, 8.0])
    parser.add_argument("--dx", type=float, default=0.1)
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "data" / "flume_width.json")
    args = parser.parse_args()
    rows = []
    print(f"{'T s':>5} {'width/L':>8} {'R %':>8} {'a_I/a - 1 %':>12} {'wall s':>7}")
    for period in args.periods:
        for width in args.widths:
            r = measure(width, period, args.dx)
            rows.append(r)
            print(f"{period:5g} {width:8.2f} {100 * r['reflection']:8.3f} "
                  f"{100 * (r['incident'] - 1):12.3f} {r['wall']:7.1f}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"command": "python bench/flume_width.py", "rows": rows},
                                   indent=1) + "\n")


if __name__ == "__main__":
    main()
