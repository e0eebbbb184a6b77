"""What the engine holds per particle (`Simulation.memory_bytes`), per formulation, with and
without the rollback copy, on the 2D benchmark lattice (dx = 1, a 0.1 m Gaussian bump on 1 m
of still water, walls), float64:

    python bench/memory_per_particle.py [SIDE]      # SIDE x SIDE particles, default 300

The engine's resident set agrees with it to 1-2 % (`cargo run --release -p shallowsph-bench
--example memory -- 1000 riemann rollback`).
"""

import sys

import numpy as np

import shallowsph as ss


def main(side: int = 300) -> None:
    length = float(side)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(length, length), dx=1.0, depth=1.0,
                     eta=lambda p: 0.1 * np.exp(-np.sum((p - 0.5 * length) ** 2, axis=1) / 25.0))
    print(f"N = {side * side}, B per particle")
    print("| formulation | with rollback | without | the copy |")
    print("| --- | --- | --- | --- |")
    for formulation in ("riemann", "continuity", "summation"):
        row = []
        for rollback in (True, False):
            sim = ss.Simulation(scene, rollback=rollback, formulation=formulation)
            sim.run(until=3 * sim.next_dt)
            row.append(sim.memory_bytes / len(sim))
        print(f"| {formulation} | {row[0]:.1f} | {row[1]:.1f} | {row[0] - row[1]:.1f} |")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
