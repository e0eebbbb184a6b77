"""PySPH's shallow-water examples next to shallowsph: particle-steps per second, same N, steps, threads.

    python bench/pysph_compare.py                 # the table in BENCHMARKS.md (about 4 minutes)
    python bench/pysph_compare.py --quick         # the examples' own resolutions only
    python bench/pysph_compare.py --repeat 5 --json rows.json
    python bench/pysph_compare.py --install-only  # just make bench/.venv-pysph

The first run makes its own virtualenv, bench/.venv-pysph (Python 3.11, `python -m venv`), and
pip-installs PyPI's pysph 1.0b2 there with pinned build and run dependencies (PINS below; pysph
is a pre-release and ships as source only, so this compiles its Cython extensions: about
3 minutes on 2 cores). PySPH then generates and compiles each example's step code on its first
run (cached in ~/.pysph/source, 15-30 s per example and build flavour).

What PySPH runs: its own examples from pysph.examples.shallow_water, unmodified except for
the resolution and the run length (command-line options, and `n` cast to int for the 2D one):

- 1d: `rectangular_dambreak_wetbed_1d` (Vacondio et al. 2012): 10 m | 5 m of water on
  [0, 2000] m, equal-mass particles at dx1 | dx2 = 2 dx1 (5 | 10 m in the example: N = 301),
  two wall particles at each end. Cubic spline, h = 1.5 dx; depth by kernel summation with
  a variable h, found by fixed-point iteration (GatherDensityEvalNextIteration, up to 10
  iterations, neighbours updated in each), grad-h correction; ParticleAcceleration with the
  Lax-Friedrichs stabilisation (visc_option=2); SWEIntegrator (one force evaluation per step,
  predictor-corrector); adaptive dt, CFL 0.3.
- 2d: `cylindrical_dambreak` (Rodriguez-Paz & Bonet 2005): a column r = 0.5 m, 1 m deep,
  over a dry bed with no walls, particles on n concentric rings (N = 2 n (n + 1); n = 50 in
  the example: N = 5100). Cubic spline, h = 1.5 dr; summation depth with a variable h by
  Newton-Raphson (up to 10 iterations); the same acceleration and integrator.

"PySPH-LF": PySPH's --openmp build of these examples does not compile: ParticleAcceleration
calls its stabilisation through a Python attribute, `self.viscous_func(...)`, which Cython
refuses inside the parallel (nogil) pair loop ("Calling gil-requiring function not allowed
without gil"); in the serial build it is a Python call for every approaching pair. The
PySPH-LF column runs the same examples with that one call replaced by a direct call to the
same PySPH function, viscosity_LF (the class source is taken from the installed pysph and
patched at run time): identical results (the run ends at the same simulated time to the last
digit), it compiles with OpenMP and is faster in serial. The 2-thread rows have PySPH-LF only.

What shallowsph runs (the /work/main/.venv python, defaults: Wendland C2, h = 1.3 dx, depth by
summation with a variable h by Newton-Raphson and grad-h terms, Monaghan viscosity with the
Morris-Monaghan switch, CFL 0.3):

- 1d: the same 10 m | 5 m dam on [0, 2000] m between walls, on a uniform lattice (unequal
  masses) with the same N.
- 2d: a disc r = 0.5 m raised to 1 m over 0.5 m of still water, in a 2 m square box with
  walls (shallowsph does not model a dry bed), a square lattice with N within 2 % of PySPH's.
- "matched" column: ours with PySPH's kernel, smoothing and stabilisation: cubic spline,
  h = 1.5 dx, Lax-Friedrichs viscosity, no switch.

Timing. Every run is a fresh subprocess. PySPH: `app.setup()` (code generation, compilation
or loading of the cached module, particles), then `solver.solve()` for warm + steps steps; a
post-step callback stamps perf_counter after every step and the integration time is the
stamp after the last step minus the stamp after the warm-up steps, so it holds exactly
`steps` iterations of PySPH's own loop (step, dt, output check) and none of the start-up,
compilation, initial force evaluation or warm-up. shallowsph: the scene and Simulation are
built, `sim.run` takes a few warm-up steps, then `sim.run` calls are timed until `sim.steps`
has grown by `steps` (dt adapts on both sides; the steps column is PySPH's count, ours is
within one step of it). Particle-steps/s = N * steps / integration time, N the fluid
particles (PySPH's wall particles are not counted). The median of --repeat runs is reported;
the machine has 2 cores and is shared, so compare the ratios of one run, not numbers across
runs. One thread: PySPH --no-openmp with OMP_NUM_THREADS=1, ours threads=1; two threads:
PySPH --openmp with OMP_NUM_THREADS=2, ours threads=2. PySPH's OpenMP loops spin at their
barriers: with anything else running on the machine its 2-thread rows collapse (10-100x
slower), so read those only from a run on an idle machine (the load average is printed).

Columns: PySPH, PySPH-LF, ours, matched: particle-steps per second; ours/PySPH: ours
(defaults) over PySPH as shipped, the issue's target (>= 20x, same threads); ours/LF and
matched/LF: over the faster PySPH-LF, the only PySPH with 2 threads.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV = ROOT / "bench" / ".venv-pysph"
OURS_PYTHON = ROOT / ".venv" / "bin" / "python"   # the dev virtualenv with shallowsph
PYSPH = "pysph==1.0b2"
# Versions that install and run together on Python 3.11 (checked 2026-12). pysph is built
# without build isolation against exactly these, so build and run use one Cython and numpy.
PINS = [
    "setuptools==65.5.0", "wheel==0.45.1", "Cython==3.3.2", "numpy==2.4.6", "mako==1.4.3",
    "MarkupSafe==3.0.4", "Beaker==1.14.1", "pytools==2026.1.1", "platformdirs==4.14.10",
    "siphash24==1.9", "typing_extensions==4.16.0", "compyle==0.9.1", "cyarray==1.2",
]

# Per case: (PySPH's resolution parameter, steps). 1d: dx1 [m], N = 1000/dx1 + 1000/(2 dx1) + 1
# (5 m is the example's own); 2d: rings n, N = 2 n (n + 1) (50 is the example's own).
CASES = {
    "1d wet dam break": dict(dim=1, sizes=[(5.0, 400), (0.05, 100)]),      # dx1 [m]
    "2d cylindrical dam break": dict(dim=2, sizes=[(50, 40), (100, 15)]),  # rings n
}
QUICK_SIZES = {"1d wet dam break": [(5.0, 400)], "2d cylindrical dam break": [(50, 40)]}
WARM_STEPS = 3

PYSPH_WORKER = r'''
import json, os, sys, time
cfg = json.loads(sys.argv[1])
out = os.getcwd()   # a temporary directory of the parent, removed after the run
if cfg["dim"] == 1:
    import pysph.examples.shallow_water.rectangular_dambreak_wetbed_1d as example
    App = example.RectangularDamBreak
    argv = ["--dx1", repr(cfg["size"]), "--dx2", repr(2 * cfg["size"])]
else:
    import pysph.examples.shallow_water.cylindrical_dambreak as example

    class App(example.CylindricalDamBreak):
        def consume_user_options(self):
            super().consume_user_options()
            self.n = int(self.n)   # the option is parsed as a float; the ring loop needs an int
    argv = ["--n", str(int(cfg["size"]))]
if cfg["variant"] == "lf":
    sys.path.insert(0, cfg["bench"])
    from pysph_compare import lf_acceleration
    example.ParticleAcceleration = lf_acceleration(out)
argv += ["--disable-output", "-q", "-d", out, "--logfile", os.path.join(out, "log"),
         "--tf", "1e9", "--max-steps", str(cfg["warm"] + cfg["steps"]),
         "--openmp" if cfg["threads"] > 1 else "--no-openmp"]
t0 = time.perf_counter()
app = App()
app.setup(argv)
setup = time.perf_counter() - t0
stamps = []
app.solver.add_post_step_callback(lambda solver: stamps.append(time.perf_counter()))
app.solver.solve(False)
w = cfg["warm"]
assert len(stamps) == w + cfg["steps"], len(stamps)
loop = stamps[-1] - stamps[w - 1]
n = app.particles[0].get_number_of_particles()
print(json.dumps(dict(n=n, steps=cfg["steps"], seconds=loop, rate=n * cfg["steps"] / loop,
                      setup=setup, t=app.solver.t)))
'''

OURS_WORKER = r'''
import json, sys, time
import numpy as np
import shallowsph as ss
cfg = json.loads(sys.argv[1])
n = cfg["n"]
if cfg["dim"] == 1:
    scene = ss.Scene(lo=(0.0,), hi=(2000.0,), dx=2000.0 / n, depth=5.0,
                     eta=lambda p: np.where(p[:, 0] < 1000.0, 5.0, 0.0))
else:
    side = int(round(n ** 0.5))
    scene = ss.Scene(lo=(-1.0, -1.0), hi=(1.0, 1.0), dx=2.0 / side, depth=0.5,
                     eta=lambda p: np.where(np.hypot(p[:, 0], p[:, 1]) < 0.5, 0.5, 0.0))
options = dict(kernel="cubic_spline", smoothing=1.5, viscosity="lax_friedrichs", switch=None) \
    if cfg["variant"] == "matched" else {}
sim = ss.Simulation(scene, threads=cfg["threads"], **options)

def advance(steps):
    sim.run(steps=steps, progress=False)

advance(cfg["warm"])
s0, t0 = sim.steps, time.perf_counter()
advance(cfg["steps"])
seconds = time.perf_counter() - t0
steps = sim.steps - s0
print(json.dumps(dict(n=len(sim), steps=steps, seconds=seconds, rate=len(sim) * steps / seconds,
                      t=sim.time)))
'''


def lf_acceleration(out: str):
    """PySPH's `ParticleAcceleration` with its stabilisation called directly (PySPH-LF, see
    the module docstring): the class's source from the installed pysph with the one call
    `self.viscous_func(...)` made `viscosity_LF(...)`, written as a module into `out` and
    imported (PySPH reads an equation's source from its file). Run inside the PySPH venv."""
    import importlib
    import inspect

    from pysph.sph.swe import basic

    src = inspect.getsource(basic.ParticleAcceleration)
    assert src.count("self.viscous_func(") == 1, "PySPH's ParticleAcceleration changed"
    with open(os.path.join(out, "pysph_swe_lf.py"), "w") as f:
        f.write("from pysph.sph.equation import Equation\n"
                "from pysph.sph.swe.basic import mu_calc, artificial_visc, viscosity_LF\n\n"
                + src.replace("self.viscous_func(", "viscosity_LF("))
    sys.path.insert(0, out)
    return importlib.import_module("pysph_swe_lf").ParticleAcceleration


def venv_python() -> pathlib.Path:
    return VENV / "bin" / "python"


def base_python() -> str:
    for candidate in ("python3.11", "python3"):
        exe = shutil.which(candidate)
        if exe:
            out = subprocess.run([exe, "-c", "import sys; print(sys.version_info[:2] == (3, 11))"],
                                 capture_output=True, text=True)
            if out.stdout.strip() == "True":
                return exe
    if sys.version_info[:2] == (3, 11):
        return sys.executable
    raise RuntimeError("no Python 3.11 found (python3.11 or python3) to make bench/.venv-pysph")


def pysph_works() -> bool:
    exe = venv_python()
    return exe.exists() and subprocess.run(
        [str(exe), "-c", "import pysph.examples.shallow_water.cylindrical_dambreak"],
        capture_output=True).returncode == 0


def install(log=print) -> float:
    """Makes bench/.venv-pysph with pysph if it is missing; returns the seconds it took."""
    if pysph_works():
        return 0.0
    t0 = time.perf_counter()
    log(f"installing {PYSPH} into {VENV.relative_to(ROOT)} (compiles C, about 3 minutes) ...")
    if not venv_python().exists():
        subprocess.run([base_python(), "-m", "venv", str(VENV)], check=True)
    pip = [str(venv_python()), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    for command in (pip + PINS, pip + ["--no-build-isolation", PYSPH]):
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            tail = "\n".join((done.stdout + done.stderr).strip().splitlines()[-25:])
            raise RuntimeError(f"pip failed: {' '.join(command[3:])}\n{tail}")
    if not pysph_works():
        raise RuntimeError("pysph installed but `import pysph.examples.shallow_water` fails")
    seconds = time.perf_counter() - t0
    log(f"installed in {seconds:.0f} s")
    return seconds


def run_worker(python, code, cfg, env):
    with tempfile.TemporaryDirectory() as tmp:
        script = pathlib.Path(tmp) / "worker.py"   # PySPH reads equation sources: not `-c`
        script.write_text(code)
        done = subprocess.run([str(python), str(script), json.dumps(cfg)], capture_output=True,
                              text=True, cwd=tmp, env=env)
    if done.returncode != 0:
        lines = [l for l in (done.stdout + done.stderr).strip().splitlines() if l.strip()]
        reason = next((l for l in lines if "not allowed without gil" in l), lines[-1] if lines else "?")
        return dict(error=reason.strip())
    return json.loads(done.stdout.strip().splitlines()[-1])


def thread_env(threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), RAYON_NUM_THREADS=str(threads))
    env.pop("VIRTUAL_ENV", None)
    return env


def median_run(python, code, cfg, repeat):
    good = []
    for _ in range(repeat):
        run = run_worker(python, code, cfg, thread_env(cfg["threads"]))
        if "error" in run:
            return run
        good.append(run)
    best = dict(good[0])
    best["rate"] = statistics.median(r["rate"] for r in good)
    best["seconds"] = statistics.median(r["seconds"] for r in good)
    best["setup_max"] = max(r.get("setup", 0.0) for r in good)
    return best


def fmt(rate):
    return f"{rate:9.3g}" if rate == rate else f"{'n/a':>9}"


def ratio(value, width):
    return f"{value:>{width}.1f}" if value == value else f"{'n/a':>{width}}"


HEADER = (f"{'case':<25} {'thr':>3} {'N':>6} {'N ours':>6} {'steps':>5} {'PySPH':>9} {'PySPH-LF':>9} "
          f"{'ours':>9} {'matched':>9} {'ours/PySPH':>10} {'ours/LF':>7} {'matched/LF':>10}")


def compare(threads=(1, 2), repeat=3, quick=False, log=print, ours_python=None):
    """Runs the comparison; prints the table through `log` and returns its rows."""
    if ours_python is None:
        ours_python = OURS_PYTHON if OURS_PYTHON.exists() else sys.executable
    install(log)
    rows, failures = [], {}
    nan = float("nan")
    log("particle-steps per second (median of %d); PySPH-LF: PySPH with its stabilisation "
        "called directly (see bench/pysph_compare.py)" % repeat)
    log(HEADER)
    log("-" * len(HEADER))
    for case, spec in CASES.items():
        dim = spec["dim"]
        for size, steps in (QUICK_SIZES[case] if quick else spec["sizes"]):
            for t in threads:
                base = dict(dim=dim, size=size, steps=steps, warm=WARM_STEPS, threads=t,
                            bench=str(ROOT / "bench"))
                result = {}
                for variant in ("shipped", "lf"):
                    if (dim, variant, t > 1) in failures:
                        result[variant] = dict(error=failures[(dim, variant, t > 1)])
                        continue
                    result[variant] = median_run(venv_python(), PYSPH_WORKER, dict(base, variant=variant), repeat)
                    if "error" in result[variant]:
                        failures[(dim, variant, t > 1)] = result[variant]["error"]
                ok = [r for r in result.values() if "error" not in r]
                if not ok:
                    log(f"{case:<25} {t:>3} PySPH failed: {result['lf']['error']}")
                    continue
                n = ok[0]["n"]
                for variant in ("default", "matched"):
                    result[variant] = median_run(ours_python, OURS_WORKER,
                                                 dict(base, n=n, variant=variant), repeat)
                rate = {k: v.get("rate", nan) for k, v in result.items()}
                row = dict(case=case, dim=dim, threads=t, n=n, n_ours=result["default"].get("n"),
                           steps=steps, pysph=rate["shipped"], pysph_lf=rate["lf"],
                           ours=rate["default"], ours_matched=rate["matched"],
                           ratio=rate["default"] / rate["shipped"], ratio_lf=rate["default"] / rate["lf"],
                           ratio_matched_lf=rate["matched"] / rate["lf"],
                           pysph_error=result["shipped"].get("error"),
                           steps_ours=result["default"].get("steps"), runs=result)
                rows.append(row)
                for variant in ("default", "matched"):
                    if "error" in result[variant]:
                        failures[("ours", variant, t)] = result[variant]["error"]
                log(f"{case:<25} {t:>3} {n:>6} {row['n_ours'] or '?':>6} {steps:>5} {fmt(rate['shipped'])} "
                    f"{fmt(rate['lf'])} {fmt(rate['default'])} {fmt(rate['matched'])} "
                    f"{ratio(row['ratio'], 10)} {ratio(row['ratio_lf'], 7)} {ratio(row['ratio_matched_lf'], 10)}")
    for (dim, variant, omp), reason in failures.items():
        if dim == "ours":
            log(f"shallowsph ({variant}, {omp} threads) failed: {reason}")
            continue
        name = "PySPH" if variant == "shipped" else "PySPH-LF"
        log(f"{name} {dim}d {'--openmp' if omp else '--no-openmp'} failed: {reason}")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="the examples' own resolutions only")
    parser.add_argument("--json", help="also write the rows here")
    parser.add_argument("--install-only", action="store_true", help="make bench/.venv-pysph and stop")
    parser.add_argument("--ours-python", help="python with shallowsph (default: .venv/bin/python)")
    args = parser.parse_args()
    t0 = time.perf_counter()
    try:
        if args.install_only:
            seconds = install()
            print(f"{PYSPH} in {VENV.relative_to(ROOT)}" + ("" if seconds else " (already there)"))
            return
        rows = compare(args.threads, args.repeat, args.quick, log=lambda s: print(s, flush=True),
                       ours_python=args.ours_python)
    except RuntimeError as error:
        print(f"PySPH comparison not run: {error}", file=sys.stderr)
        sys.exit(1)
    print(f"({time.perf_counter() - t0:.0f} s; load average at the end {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores)")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
