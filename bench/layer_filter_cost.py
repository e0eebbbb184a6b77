"""Cost per step of a layer setting: the lattice filter or the drift sink (issue 12's cost
table; BENCHMARKS.md).

    python bench/layer_filter_cost.py                      # filter 0 against 0.2 (default)
    python bench/layer_filter_cost.py --knob drift --values 0 0.1

A 12 m box at dx 0.1 with 3 m layers on all four sides (56 % of the 32 400 particles in
layers), a radial pulse; the layers with each value of the knob, alternating in one
process, 4 repetitions of 1 s of simulated time after 0.2 s of warm-up: medians and the
ratio of the last value to the first, and the engine's bytes per particle.
"""
import argparse
import statistics
import time

import numpy as np

import shallowsph as ss

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--knob", choices=("filter", "drift"), default="filter")
parser.add_argument("--values", type=float, nargs="+", default=[0.0, 0.2])
args = parser.parse_args()


def make(value):
    layer = ss.AbsorbingLayer(3.0, **{args.knob: value})
    sc = ss.Scene(lo=(0.0, 0.0), hi=(12.0, 12.0), dx=0.1, depth=1.0,
                  eta=lambda p: 0.01 * np.exp(-np.sum((p - 8.4) ** 2, axis=1) / 1.5**2),
                  boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})
    return ss.Simulation(sc)


res = {v: [] for v in args.values}
memory = {}
for rep in range(4):
    for v in args.values:
        sim = make(v)
        sim.run(until=0.2, progress=False)
        s0 = sim.steps
        t = time.perf_counter()
        sim.run(until=1.2, progress=False)
        res[v].append((time.perf_counter() - t) / ((sim.steps - s0) * len(sim)) * 1e9)
        memory[v] = sim.memory_bytes / len(sim)
for v, times in res.items():
    print(f"{args.knob} {v}: median {statistics.median(times):.0f} ns/particle-step",
          [round(x) for x in times], f"{memory[v]:.0f} B/particle")
first, last = args.values[0], args.values[-1]
print("ratio", statistics.median(res[last]) / statistics.median(res[first]))
