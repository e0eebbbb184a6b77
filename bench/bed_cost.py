"""Cost of the coast terms (issue 15): the 2D default step on a flat scene, the same over a
bed given as a number (the bed and free-edge machinery on, nothing varying), over a varying
bed (with and without the overlap relaxation, `overlap=0`), and with Manning friction; ns
per particle-step, median of --repeat runs, 2 threads.

    python bench/bed_cost.py                                  # this build
    python bench/bed_cost.py --ab-overlap    # the varying bed with and without the overlap
                                             # relaxation, interleaved run by run
    PYTHONPATH=/path/to/old/python python bench/bed_cost.py --flat-only   # another build

Compare the flat row of two builds run one after the other, and the rows of one build with
each other (ratios), not numbers across machines.
"""

import argparse
import statistics
import time

import numpy as np
import shallowsph as ss

parser = argparse.ArgumentParser()
parser.add_argument("--n", type=float, default=1e5)
parser.add_argument("--steps", type=int, default=40)
parser.add_argument("--repeat", type=int, default=5)
parser.add_argument("--flat-only", action="store_true")
parser.add_argument("--ab-overlap", action="store_true")
args = parser.parse_args()

side = 100.0
dx = side / np.sqrt(args.n)
hump = lambda p: 0.01 * np.exp(-np.sum((p - 0.5 * side) ** 2, axis=1) / 4.0)
varying = dict(bed=lambda p: 0.2 * np.sin(p[:, 0] / 7.0) * np.cos(p[:, 1] / 5.0), level=1.0,
               eta=hump)
cases = {"flat (depth = 1)": (dict(depth=1.0, eta=hump), {})}
if not args.flat_only:
    cases["bed = 0, level = 1"] = (dict(bed=0.0, level=1.0, eta=hump), {})
    cases["varying bed"] = (varying, {})
    cases["varying bed, overlap=0"] = (varying, dict(overlap=0.0))
    cases["flat + Manning"] = (dict(depth=1.0, eta=hump, friction=ss.Manning(0.02)), {})

if args.ab_overlap:
    # The two alternate run by run, so the machine's drifts fall on both alike.
    scene = ss.Scene(lo=(0.0, 0.0), hi=(side, side), dx=dx, **varying)
    times = {0.0: [], 0.1: []}
    for _ in range(args.repeat):
        for overlap in times:
            sim = ss.Simulation(scene, threads=2, overlap=overlap)
            sim.run(steps=5)
            t0 = time.perf_counter()
            sim.run(steps=args.steps)
            times[overlap].append((time.perf_counter() - t0) / args.steps / len(sim) * 1e9)
    ratios = [b / a for a, b in zip(times[0.0], times[0.1])]
    for overlap, t in times.items():
        print(f"varying bed, overlap={overlap}: {statistics.median(t):7.0f} ns/particle-step "
              f"(runs {', '.join(f'{x:.0f}' for x in t)})")
    print(f"overlap 0.1 / 0: median of the run-by-run ratios {statistics.median(ratios):.3f} "
          f"({', '.join(f'{r:.3f}' for r in ratios)})")
    cases = {}

for name, (kw, options) in cases.items():
    scene = ss.Scene(lo=(0.0, 0.0), hi=(side, side), dx=dx, **kw)
    times = []
    for _ in range(args.repeat):
        sim = ss.Simulation(scene, threads=2, **options)
        sim.run(steps=5)
        t0 = time.perf_counter()
        sim.run(steps=args.steps)
        times.append((time.perf_counter() - t0) / args.steps / len(sim) * 1e9)
    print(f"{name:22s} N = {len(sim):7d}: {statistics.median(times):7.0f} ns/particle-step "
          f"(runs {', '.join(f'{t:.0f}' for t in times)})")
