"""What a wave maker costs per step: plain layers, a RegularWave, a 128-component JONSWAP sea
and the RegularWave as a Python function, in the same tank, side by side.

    python bench/maker_cost.py            # 1D flume and 2D basin, 3 repeats (about 6 minutes)

The tanks of docs/wave-tank.md: a 1D flume (T = 4 s, 6 wavelengths, layers one wavelength
wide, dx = 0.05 m) and a 2D basin periodic in y (30 degrees, dx = 0.25 m). Each is run for
the same number of steps with each maker; the median wall time per step of 3 repeats, and
the ratio to plain layers, are printed (the machine is shared: compare within one run).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import shallowsph as ss

G, H, PERIOD, A = 9.81, 1.0, 4.0, 0.001
C = math.sqrt(G * H)
LAM = C * PERIOD


def tank(dim: int, maker) -> ss.Scene:
    if dim == 1:
        lo, hi, dx, sides = (0.0,), (6 * LAM,), 0.05, {}
    else:
        lo, hi, dx, sides = (0.0, 0.0), (3 * LAM, 2 * LAM), 0.25, {"y-": "periodic",
                                                                 "y+": "periodic"}
    return ss.Scene(lo=lo, hi=hi, dx=dx, depth=H,
                    boundaries={"x-": ss.AbsorbingLayer(width=LAM, incident=maker),
                                "x+": ss.AbsorbingLayer(width=LAM), **sides})


def makers(dim: int) -> dict:
    theta = 0.0 if dim == 1 else math.radians(30.0)
    regular = ss.RegularWave(amplitude=A, period=PERIOD, direction=theta)
    origin = [0.0] if dim == 1 else [0.0, LAM]
    return {
        "plain layers": None,
        "RegularWave": regular,
        "JONSWAP, 128 components": ss.IrregularWave.jonswap(hs=0.002, tp=PERIOD,
                                                            direction=theta),
        "RegularWave as a function": lambda p, t: regular.at(p, t, H, origin=origin),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, nargs=2, default=[2000, 200],
                        help="steps timed in 1D and in 2D")
    parser.add_argument("--dims", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    for dim in args.dims:
        steps = args.steps[dim - 1]
        rows = {}
        for _ in range(args.repeats):
            for name, maker in makers(dim).items():
                sim = ss.Simulation(tank(dim, maker))
                sim.run(until=1e9, steps=10)  # warm up
                start = time.perf_counter()
                sim.run(until=1e9, steps=steps)
                rows.setdefault(name, []).append((time.perf_counter() - start) / steps)
        scene = tank(dim, None)
        in_maker = int(np.sum(scene.initial_state()["position"][:, 0] < 0.0))
        print(f"{dim}D: {scene.n_particles} particles, {in_maker} in the maker")
        base = statistics.median(rows["plain layers"])
        for name, times in rows.items():
            t = statistics.median(times)
            print(f"  {name:28s} {1e3 * t:8.3f} ms/step  x{t / base:5.2f}")


if __name__ == "__main__":
    main()
