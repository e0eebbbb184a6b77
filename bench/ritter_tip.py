"""The leading particles of Ritter's dam break (1 m | dry bed, t = 0.05 ... 1 s).

For the two leading particles it prints their position over 2 c0 t, their velocity over
2 c0, the Riemann invariant (u + 2c) / 2 c0 (1 everywhere in the exact fan, so no water may
have more), their depth and their volume (docs/coast.md, "What the tip does wrong"); at the end, the
depth profile's mean |error| over the wet region in % of h0 (the measure of
tests/test_coast.py) and the leading particle against 2 c0 t.

    python bench/ritter_tip.py 0.01                  # dx, no splitting
    python bench/ritter_tip.py 0.005 --split 2       # split_spacing = 2
    python bench/ritter_tip.py 0.01 --cfl 0.1
    python bench/ritter_tip.py 0.01 --pressure symmetric
    python bench/ritter_tip.py 0.005 --split 1.2 --start 0.05   # from the exact fan at 0.05 s
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import shallowsph as ss

G = 9.81


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dx", type=float, help="particle spacing [m]")
    parser.add_argument("--split", type=float, default=None, help="split_spacing (default: off)")
    parser.add_argument("--cfl", type=float, default=None)
    parser.add_argument("--pressure", default=None, help="the pressure form (default: its default)")
    parser.add_argument("--start", type=float, default=0.0,
                        help="start from the exact solution at this time [s] (default: the dam)")
    args = parser.parse_args()
    options = {}
    if args.split is not None:
        options["split_spacing"] = args.split
    if args.cfl is not None:
        options["cfl"] = args.cfl
    if args.pressure is not None:
        options["pressure"] = args.pressure
    t0 = args.start
    if t0 > 0.0:
        start = dict(eta=lambda p: ss.analysis.ritter(p[:, 0], t0, 1.0)[0] - 1.0,
                     velocity=lambda p: ss.analysis.ritter(p[:, 0], t0, 1.0)[1][:, None])
    else:
        start = dict(eta=lambda p: np.where(p[:, 0] < 0.0, 0.0, -1.0))
    scene = ss.Scene(lo=(-8.0,), hi=(12.0,), dx=args.dx, bed=0.0, level=1.0, **start)
    sim = ss.Simulation(scene, **options)
    c0 = math.sqrt(G)
    print("t [s], particles; then per leading particle: x / 2 c0 t, u / 2 c0, (u + 2c) / 2 c0, "
          "depth [m], volume [m^2]")
    for t in (0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0):
        if t <= t0:
            continue
        sim.run(until=t - t0, progress=False)
        p = sim.particles()
        x = p["position"][:, 0]
        cells = []
        for i in np.argsort(x)[::-1][:2]:
            u, depth = p["velocity"][i, 0], p["depth"][i]
            cells.append(f"{x[i] / (2 * c0 * t):.4f} {u / (2 * c0):.4f} "
                         f"{(u + 2 * math.sqrt(G * depth)) / (2 * c0):.4f} {depth:.2e} "
                         f"{p['volume'][i]:.2e}")
        print(f"{t:4.2f} {len(x):6d}  " + "  |  ".join(cells), flush=True)
    t = 1.0
    xs = np.linspace(-1.35 * c0 * t, 1.6 * c0 * t, 600)
    exact, _ = ss.analysis.ritter(xs, t, 1.0)
    wet = exact > 0
    error = np.mean(np.abs(np.nan_to_num(sim.depth_at(xs[:, None]))[wet] - exact[wet]))
    front = sim.particles()["position"][:, 0].max() / (2 * c0 * t) - 1
    print(f"profile mean |error| {100 * error:.3f} % of h0, leading particle {100 * front:+.2f} %")


if __name__ == "__main__":
    main()
