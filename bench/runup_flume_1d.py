"""A steep regular wave's runup in a 1D flume over long runs: the maker, the count, the swash.

A flume 0.5 m deep, a regular wave (``--amplitude``, default a = 5 cm, T = 3 s: a/H = 0.1)
from a maker 4 m wide at x-, a 1:10 beach from x = 8 m (the still shoreline at 13 m),
dx = 0.02, the far end a wall at ``--end`` (14 m: 10 cm above the level; 16 m: beyond the
runup). Every 10 s it prints the count (the layers split and merge by default), the maker's
particles, the highest particle up the beach, the domain's water volume, the largest speed,
the wave energy and the wall time; at the end (or where the run stops) the dozen particles
highest up the beach: position, depth, surface above the level, velocity, water, h.

    python bench/runup_flume_1d.py                       # end at 14 m, to 120 s
    python bench/runup_flume_1d.py --end 16
    python bench/runup_flume_1d.py --end 16 --option layer_split_spacing=None

Results (docs/coast.md, "Left", 2026-12-24): with the end at 14 m the run diverges at
16.1 s with or without the layers' refilling; with 16 m it runs 120 s, but the shoreline
recedes from 13.45 m to 9.8 m while the mean level holds (without refilling the maker
empties at 56 s).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import shallowsph as ss
from runup_flume_2d import simulation_options


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--until", type=float, default=120.0)
    parser.add_argument("--end", type=float, default=14.0, help="the far wall's x [m]")
    parser.add_argument("--amplitude", type=float, default=0.05, help="wave amplitude [m]")
    parser.add_argument("--option", action="append", default=[], metavar="K=V",
                        help="a Simulation option (a number, or None)")
    args = parser.parse_args()
    wave = ss.RegularWave(amplitude=args.amplitude, period=3.0)
    scene = ss.Scene(lo=(0.0,), hi=(args.end,), dx=0.02,
                     bed=lambda p: np.maximum(0.0, (p[:, 0] - 8.0) / 10.0), level=0.5,
                     boundaries={"x-": ss.AbsorbingLayer(width=4.0, incident=wave),
                                 "x+": "wall"})
    sim = ss.Simulation(scene, **simulation_options(args.option))
    n, wall = len(sim), time.perf_counter()
    for t in np.arange(10.0, args.until + 1e-9, 10.0):
        try:
            sim.run(until=float(t))
        except ss.ShallowSphError as error:
            print(f"stopped at {sim.time:.2f} s: {type(error).__name__}: {str(error)[:160]}")
            break
        p, d = sim.particles(), sim.diagnostics()
        x = p["position"][:, 0]
        print(f"t {t:5.0f} s  N {len(sim)} ({len(sim) / n:.2f}x)  maker {np.sum(x < 0):4d}  "
              f"highest x {x.max():6.3f} m  volume {d['volume']:.4f} m^2  "
              f"max |v| {np.abs(p['velocity']).max():.3f} m/s  wave energy "
              f"{d['wave_energy']:.4e}  wall {time.perf_counter() - wall:4.0f} s", flush=True)
    p = sim.particles()
    print("the highest particles: x [m], depth [m], surface above the level [m], u [m/s], "
          "water [m^2], h [m]")
    for i in np.argsort(p["position"][:, 0])[-12:]:
        print(f"{p['position'][i, 0]:8.3f} {p['depth'][i]:8.4f} "
              f"{p['depth'][i] + p['bed'][i] - 0.5:+8.4f} {p['velocity'][i, 0]:+7.3f} "
              f"{p['volume'][i]:9.2e} {p['smoothing_length'][i]:6.3f}")


if __name__ == "__main__":
    main()
