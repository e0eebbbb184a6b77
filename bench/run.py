"""Speed benchmark: ns per particle-step of shallowsph next to ../shared/bench/sph_limit.c.

    python bench/run.py                 # the table in BENCHMARKS.md (a few minutes)
    python bench/run.py --quick         # N up to 1e5
    python bench/run.py --sizes 1e4 1e5 --threads 1 2 --dims 2
    python bench/run.py --pysph         # and PySPH's shallow-water examples (bench/pysph_compare.py)
    python bench/run.py --riemann-limit # the default scheme against bench/riemann_limit.c

Each configuration runs in a fresh subprocess (so its peak memory can be read from
getrusage), first a warm-up run, then a timed run of a fixed number of steps; the median of
--repeat timed runs is reported. sph_limit (a tight C step: Wendland C2, h = 1.3 dx, summation
depth, Monaghan viscosity; build line in its header) runs in the same session, same N, same
threads, and the ratio ours/C is printed. With --riemann-limit, bench/riemann_limit.c (a tight C
step of the default scheme, the same arithmetic: bench/riemann_limit_check.py checks it against
the engine to round-off) runs beside it, same N, steps and threads, with the rollback copy the
default keeps, and ours/RL is printed; the rows are then the default scheme's (riemann) unless
--formulations says otherwise. Wall-clock numbers are noisy on a shared machine:
compare ratios measured side by side, not numbers across runs. With --pysph the table of
bench/pysph_compare.py follows (PySPH's 1D wet and 2D cylindrical dam breaks against ours,
particle-steps per second, same N, steps and threads; its first run installs PySPH into
bench/.venv-pysph, about 3 minutes).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
C_SOURCE = ROOT.parent / "shared" / "bench" / "sph_limit.c"
RL_SOURCE = ROOT / "bench" / "riemann_limit.c"

WORKER = r"""
import json, math, resource, sys, time
import numpy as np
cfg = json.loads(sys.argv[1])
import shallowsph as ss
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
dim, n = cfg["dim"], int(cfg["n"])
side = int(round(n ** (1.0 / dim)))
length = float(side)   # dx = 1 m, like sph_limit
centre = 0.5 * length
eta = lambda p: 0.1 * np.exp(-np.sum((p - centre) ** 2, axis=1) / 25.0)
scene = ss.Scene(lo=(0.0,) * dim, hi=(length,) * dim, dx=1.0, depth=1.0, eta=eta)
# "fixed-h": the summation with a fixed smoothing length, sph_limit's configuration.
formulation = cfg["formulation"]
options = dict(threads=cfg["threads"], precision=cfg["precision"])
if formulation == "fixed-h":
    options.update(formulation="summation", smoothing_length="fixed")
else:
    options.update(formulation=formulation)
options.update(cfg.get("options", {}))
sim = ss.Simulation(scene, **options)
sim.run(steps=2)                          # warm-up: caches, thread pool, page faults
times = []
for _ in range(cfg["repeat"]):
    s0, t0 = sim.steps, time.perf_counter()
    sim.run(steps=cfg["steps"])
    times.append((time.perf_counter() - t0) / ((sim.steps - s0) * len(sim)))
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base
# Pairs per particle on the initial lattice within the support 2h, h = 1.3 dx.
r = 2 * 1.3
k = np.arange(-3, 4)
grid = np.stack(np.meshgrid(*([k] * dim)), -1).reshape(-1, dim)
pairs = int(np.sum(np.sum(grid ** 2, axis=1) < r * r)) - 1
print(json.dumps(dict(ns=1e9 * sorted(times)[len(times) // 2], n=len(sim),
                      bytes=peak * 1024 / len(sim), engine=sim.memory_bytes / len(sim), pairs=pairs)))
"""


def run_ours(cfg):
    out = subprocess.run([sys.executable, "-c", WORKER, json.dumps(cfg)], capture_output=True,
                         text=True, check=True, env=dict(os.environ, RAYON_NUM_THREADS=str(cfg["threads"])))
    return json.loads(out.stdout.strip().splitlines()[-1])


def build_c(directory, source=C_SOURCE):
    exe = pathlib.Path(directory) / source.stem
    subprocess.run(["gcc", "-O3", "-march=native", "-fopenmp", "-o", str(exe), str(source), "-lm"], check=True)
    return exe


def run_c(exe, dim, n, threads, steps, repeat, extra=()):
    values = []
    for _ in range(repeat):
        out = subprocess.run([str(exe), str(dim), str(int(n)), str(steps), *extra], capture_output=True, text=True,
                             check=True, env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
        values.append(float(re.search(r"ns/particle-step=([\d.]+)", out.stdout).group(1)))
    return statistics.median(values)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", nargs="+", type=float, default=[1e3, 1e4, 1e5, 1e6])
    parser.add_argument("--dims", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--precisions", nargs="+", default=["float64", "float32"])
    parser.add_argument("--formulations", nargs="+", default=None,
                        help="summation (variable h), fixed-h (summation at fixed h: sph_limit's "
                             "configuration), continuity; default all three in 2D, where the "
                             "sph_limit target is set, and summation and continuity in 1D")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="sizes 1e3..1e5")
    parser.add_argument("--json", help="also write the rows here")
    parser.add_argument("--terms", action="store_true", help="also time the optional terms")
    parser.add_argument("--riemann-limit", action="store_true",
                        help="also time bench/riemann_limit.c, a tight C step of the default scheme (with "
                             "the rollback copy the default keeps), and print ours/RL; the rows are then "
                             "the default scheme's (riemann) unless --formulations is given")
    parser.add_argument("--pysph", action="store_true",
                        help="also compare with PySPH's shallow-water examples (bench/pysph_compare.py)")
    args = parser.parse_args()
    sizes = [s for s in args.sizes if s <= 1e5] if args.quick else args.sizes
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        exe = build_c(tmp) if C_SOURCE.exists() else None
        rl_exe = build_c(tmp, RL_SOURCE) if args.riemann_limit else None
        header = (f"{'dim':>3} {'N':>8} {'thr':>3} {'prec':>7} {'formulation':>11} {'ns/p-step':>9} "
                  f"{'C ns/p-step':>11} {'ours/C':>6} {'Mpair/s':>8} {'B/p peak':>8} {'B/p engine':>10}"
                  + (f" {'RL ns/p-step':>12} {'ours/RL':>7}" if rl_exe else ""))
        print(header)
        print("-" * len(header))
        for dim in args.dims:
            for n in sizes:
                steps = max(3, min(50, int(2e6 / n)))
                for threads in args.threads:
                    c_ns = run_c(exe, dim, n, threads, steps, args.repeat) if exe else math.nan
                    rl_ns = run_c(rl_exe, dim, n, threads, steps, args.repeat, ["1"]) if rl_exe else math.nan
                    for precision in args.precisions:
                        formulations = args.formulations or (
                            ["riemann"] if rl_exe else
                            ["summation", "fixed-h", "continuity"] if dim == 2 else ["summation", "continuity"])
                        for formulation in formulations:
                            cfg = dict(dim=dim, n=n, threads=threads, precision=precision,
                                       formulation=formulation, steps=steps, repeat=args.repeat)
                            r = run_ours(cfg)
                            row = dict(cfg, ns=r["ns"], c_ns=c_ns, ratio=r["ns"] / c_ns,
                                       mpairs=r["pairs"] / r["ns"] * 1e3, bytes=r["bytes"],
                                       engine=r["engine"], n_actual=r["n"])
                            if rl_exe:
                                row.update(rl_ns=rl_ns, ratio_rl=r["ns"] / rl_ns)
                            rows.append(row)
                            print(f"{dim:>3} {r['n']:>8} {threads:>3} {precision:>7} {formulation:>11} "
                                  f"{r['ns']:>9.1f} {c_ns:>11.1f} {row['ratio']:>6.2f} {row['mpairs']:>8.1f} "
                                  f"{r['bytes']:>8.0f} {r['engine']:>10.0f}"
                                  + (f" {rl_ns:>12.1f} {row['ratio_rl']:>7.2f}" if rl_exe else ""), flush=True)
        if args.terms:
            # A scene models only what it asks for: the same still 2D scene, every optional term
            # off, against the defaults (viscosity with its switch) and against a layered scene.
            print()
            print("optional terms, 2D, N = 1e5, 2 threads, float64, summation unless noted:")
            base = dict(dim=2, n=1e5, threads=2, precision="float64", steps=20, repeat=args.repeat)
            for label, extra in (
                ("bare: no viscosity, no switch", dict(formulation="summation", options=dict(viscosity="none", switch=None))),
                ("default: Monaghan + switch", dict(formulation="summation")),
                ("default, rollback=False", dict(formulation="summation", options=dict(rollback=False))),
                ("fixed h, no viscosity, no switch", dict(formulation="fixed-h", options=dict(viscosity="none", switch=None))),
                ("continuity, difference form, no viscosity", dict(formulation="continuity", options=dict(pressure="difference", viscosity="none", switch=None))),
            ):
                r = run_ours(dict(base, **extra))
                print(f"  {label:45s} {r['ns']:8.1f} ns/particle-step  {r['engine']:5.0f} B/particle (engine)")
                rows.append(dict(base, **extra, ns=r["ns"], label=label))
    if args.pysph:
        # PySPH on its own cases, same N, steps and threads; --quick: the examples' resolutions.
        import pysph_compare
        print()
        try:
            pysph_rows = pysph_compare.compare(args.threads, args.repeat, args.quick,
                                               log=lambda s: print(s, flush=True),
                                               ours_python=sys.executable)
        except RuntimeError as error:
            print(f"PySPH comparison not run: {error}")
            pysph_rows = []
        rows.extend(dict(r, table="pysph") for r in pysph_rows)
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
