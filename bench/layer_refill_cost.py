"""What the layers' refilling (``layer_split_spacing``, on by default) costs a scene that
never needs it: a 2D Gaussian hump in a 20 m box with 4 m absorbing layers on every side
(dx = 0.1 m), its waves too small to stretch any particle to 1.5 dx, run with the default
and with ``layer_split_spacing=None`` side by side, alternating in one process.

    python bench/layer_refill_cost.py                 # 7 pairs of 100 steps, one thread
    python bench/layer_refill_cost.py --threads 2 --pairs 9

Prints ns per particle-step of each, their medians and the ratio, and checks that the two
runs' states are bitwise the same (no particle was split or merged).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import shallowsph as ss


def scene(length: float = 20.0, width: float = 4.0, dx: float = 0.1) -> ss.Scene:
    return ss.Scene(lo=(0.0, 0.0), hi=(length, length), dx=dx, depth=1.0,
                    eta=ss.shape("gaussian", center=[length / 2, length / 2], width=1.0,
                                 amplitude=0.01),
                    boundaries={s: ss.AbsorbingLayer(width=width)
                                for s in ("x-", "x+", "y-", "y+")})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pairs", type=int, default=7)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    sc = scene()
    sims = {"default": ss.Simulation(sc, threads=args.threads),
            "off": ss.Simulation(sc, threads=args.threads, layer_split_spacing=None)}
    for sim in sims.values():
        sim.run(steps=20, until=1e9)
    times = {k: [] for k in sims}
    for _ in range(args.pairs):
        for name, sim in sims.items():
            start = time.perf_counter()
            sim.run(steps=args.steps, until=1e9)
            times[name].append(1e9 * (time.perf_counter() - start) / (len(sim) * args.steps))
    for name, ns in times.items():
        print(f"{name:>8}: {' '.join(f'{t:6.1f}' for t in ns)}  median {statistics.median(ns):6.1f}"
              " ns per particle-step")
    ratio = statistics.median(times["default"]) / statistics.median(times["off"])
    print(f"default / off = {ratio:.3f} ({len(sims['off'])} particles, {args.threads} thread(s))")
    a, b = (s.particles() for s in sims.values())
    same = len(a["depth"]) == len(b["depth"]) and all(
        np.array_equal(a[k], b[k]) for k in ("position", "velocity", "depth"))
    print(f"states bitwise the same: {same}")


if __name__ == "__main__":
    main()
