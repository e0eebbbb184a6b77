"""Cost of the absorbing layers' lattice filter per step (issue 12's cost table; BENCHMARKS.md).

    python bench/layer_filter_cost.py

A 12 m box at dx 0.1 with 3 m layers on all four sides (56 % of the 32 400 particles in
layers), a radial pulse; the default layer (filter 0.2) against filter=0, alternating in one
process, 4 repetitions of 1 s of simulated time after 0.2 s of warm-up: medians and ratio.
"""
import time, numpy as np, shallowsph as ss, statistics
def make(f):
    layer = ss.AbsorbingLayer(3.0, filter=f)
    sc = ss.Scene(lo=(0.0, 0.0), hi=(12.0, 12.0), dx=0.1, depth=1.0,
                  eta=lambda p: 0.01 * np.exp(-np.sum((p - 8.4) ** 2, axis=1) / 1.5**2),
                  boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})
    return ss.Simulation(sc)
res = {0.0: [], 0.2: []}
for rep in range(4):
    for f in (0.0, 0.2):
        sim = make(f); sim.run(until=0.2, progress=False)
        s0 = sim.steps; t = time.perf_counter(); sim.run(until=1.2, progress=False)
        res[f].append((time.perf_counter() - t) / ((sim.steps - s0) * len(sim)) * 1e9)
for f, v in res.items():
    print(f, f"median {statistics.median(v):.0f} ns/particle-step", [round(x) for x in v], len(make(f)))
print("ratio", statistics.median(res[0.2]) / statistics.median(res[0.0]))
