"""ns per particle-step of a 2D layered scene with a given build of the core loaded as
shallowsph._core, for A/B timings of two builds in one run (BENCHMARKS.md, 2026-12-24).

    python bench/ab_step_time.py path/to/lib_core.so [box_length=20] [layer_width=4]

Alternate two builds' processes and report medians and ratios. A build from before
LayerEmptied gets a stand-in class so that the package imports.
"""
import importlib.util, sys, time
so = sys.argv[1]
spec = importlib.util.spec_from_file_location("shallowsph._core", so)
m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)
if not hasattr(m, "LayerEmptied"):
    m.LayerEmptied = type("LayerEmptied", (m.ShallowSphError,), {})
sys.modules["shallowsph._core"] = m
import numpy as np, shallowsph as ss
L = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
w = float(sys.argv[3]) if len(sys.argv) > 3 else 4.0
dx = 0.1
scene = ss.Scene(lo=(0.0, 0.0), hi=(L, L), dx=dx, depth=1.0,
                 eta=ss.shape("gaussian", center=[L / 2, L / 2], width=1.0, amplitude=0.01),
                 boundaries={s: ss.AbsorbingLayer(width=w) for s in ("x-", "x+", "y-", "y+")})
sim = ss.Simulation(scene)
sim.run(steps=20, until=1e9)
n0, t0 = sim.steps, time.perf_counter()
sim.run(steps=150, until=1e9)
el = time.perf_counter() - t0
print(f"{1e9 * el / (len(sim) * (sim.steps - n0)):.1f}")
