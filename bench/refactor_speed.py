"""Per-step cost of two 2D scenes, for comparing two builds side by side (issue 10's check that
the move changed no speed): a layered continuity run (the absorbing study's 12 m box, 8100
particles) and a summation run (dx = 0.1, 14400 particles).

    PYTHONPATH=/path/to/old/python python bench/refactor_speed.py   # old build
    python bench/refactor_speed.py                                  # this build
"""

import time, numpy as np, shallowsph as ss
H = 1.0
lay = ss.AbsorbingLayer(3.0, tangential=0.0)
scene = ss.Scene(lo=(0.0, 0.0), hi=(12.0, 12.0), dx=0.2, depth=H,
                 eta=lambda p: 0.01 * np.exp(-np.sum((p - 8.4) ** 2, axis=1) / 1.5**2),
                 boundaries={s: lay for s in ("x-", "x+", "y-", "y+")})
sim = ss.Simulation(scene)
t0 = time.perf_counter(); sim.run(until=10.0); t1 = time.perf_counter()
print(f"layered 2D continuity: {sim.steps} steps {t1-t0:.2f} s, {(t1-t0)/sim.steps/len(sim)*1e6:.3f} us/particle-step")
scene = ss.Scene(lo=(0.0, 0.0), hi=(12.0, 12.0), dx=0.1, depth=H,
                 eta=lambda p: 0.01 * np.exp(-np.sum((p - 6) ** 2, axis=1) / 1.5**2))
sim = ss.Simulation(scene)
t0 = time.perf_counter(); sim.run(until=1.0); t1 = time.perf_counter()
print(f"2D summation: {sim.steps} steps {t1-t0:.2f} s, {(t1-t0)/sim.steps/len(sim)*1e6:.3f} us/particle-step")
