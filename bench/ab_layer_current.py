"""Wall time and particle count of issue 11's 1D bore through 2 m layers with
``split_spacing=1.5``, to 40 s, with a given build of the core loaded as shallowsph._core:
for an A/B of two builds in one run (BENCHMARKS.md, 2026-12-24, merging).

    python bench/ab_layer_current.py path/to/lib_core.so [until=40]

A build from before particle ids (no ``origins``) gets its old still-depth bookkeeping.
"""
import importlib.util, sys, time
so = sys.argv[1]
spec = importlib.util.spec_from_file_location("shallowsph._core", so)
m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)
sys.modules["shallowsph._core"] = m
import numpy as np, shallowsph as ss
if not hasattr(m.CoreSimulation, "origins"):
    def _old_still(self):
        known = len(self._still)
        if len(self._sim) > known:
            still = np.empty(len(self._sim)); still[:known] = self._still
            for k, parent in enumerate(self._sim.split_parents(known), start=known):
                still[k] = still[parent]
            self._still = still
        return self._still
    ss.Simulation._still_depth = property(_old_still)
until = float(sys.argv[2]) if len(sys.argv) > 2 else 40.0
scene = ss.Scene(lo=(-10.0,), hi=(10.0,), dx=0.02, depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5),
                 boundaries={"x-": ss.AbsorbingLayer(width=2.0), "x+": ss.AbsorbingLayer(width=2.0)})
sim = ss.Simulation(scene, split_spacing=1.5, threads=2)
t0 = time.perf_counter()
sim.run(until=until)
x = sim.particles()["position"][:, 0]
print(f"{time.perf_counter() - t0:.2f} {len(sim)} {int(np.sum(x > 10))} {sim.steps}")
