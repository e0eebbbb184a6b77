"""What one particle of large smoothing length costs all the others (issue 13: "cost per
particle-step flat"; found and mostly fixed 2026-12-25).

A 2D lake at rest on a 100 x 100 lattice (dx = 0.1 m, 1 m deep, walls), one thread, with
one particle in the middle given `growth`^2 times the lattice's area (so its h, following
its spacing, is `growth` times the others'), over a flat bed and over `bed=0` (the coast
terms). Prints the median wall time per particle-step over `--repeat` runs of 20 steps.

    python bench/one_large_h.py
    python bench/one_large_h.py --growth 1 2 3 5 --repeat 3

Every particle's search used to reach as far as the largest h in the run let any pair
reach (h_k + h_max for the pair sums, 2 h_max for the force pass's blend sensor), so a
thin film's particle whose h grew as it spread slowed the whole run: 5x the others' h made
every step 5-6x dearer. Now the pair sums skip the cells no pair's support reaches, and
the sensor looks at most twice a particle's own support (`Sums::each_pair`,
`Sums::each_candidate`, rust/core/src/neighbours/cloud.rs): 2-3x at 5x (BENCHMARKS.md,
2026-12-25).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import shallowsph as ss


def cost(growth: float, bed: bool, n: int = 100, dx: float = 0.1, steps: int = 20) -> float:
    lattice = np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), -1)
    points = (lattice.reshape(-1, 2) + 0.5) * dx
    area = np.full(len(points), dx * dx)
    area[len(points) // 2 + n // 2] *= growth**2
    options = dict(depth=np.full(len(points), 1.0), area=area)
    if bed:
        options.update(bed=0.0, level=1.0)
    scene = ss.Scene.from_particles((0.0, 0.0), (n * dx, n * dx), points, **options)
    sim = ss.Simulation(scene, threads=1)
    sim.run(steps=2, progress=False)
    start = time.perf_counter()
    sim.run(steps=steps, progress=False)
    return (time.perf_counter() - start) / steps / len(sim)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--growth", type=float, nargs="+", default=[1.0, 2.0, 3.0, 5.0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print("| the one particle's h / the others' | flat bed [us/particle-step] | bed = 0 | "
          "flat / its growth 1 |")
    print("| --- | --- | --- | --- |")
    first = None
    for growth in args.growth:
        flat = statistics.median(cost(growth, False) for _ in range(args.repeat))
        bed = statistics.median(cost(growth, True) for _ in range(args.repeat))
        first = first or flat
        print(f"| {growth:g} | {1e6 * flat:.2f} | {1e6 * bed:.2f} | {flat / first:.1f} |",
              flush=True)


if __name__ == "__main__":
    main()
