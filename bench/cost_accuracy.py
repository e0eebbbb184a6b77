"""Cost to reach an accuracy (issue 13): error against wall time, shallowsph and ANUGA, 2D.

    python bench/cost_accuracy.py --anuga-python /path/to/venv/bin/python   # the table and figure
    python bench/cost_accuracy.py --quick                                  # coarse rows only
    python bench/cost_accuracy.py --cases gauss2d --codes shallowsph --presets fast

PySPH (its shallow-water scheme, as its own 2D example runs it; `worker_pysph` says what
that is) runs in bench/.venv-pysph, which `python bench/pysph_compare.py --install-only`
makes (pysph 1.0b2 from source, about 4 minutes), or in `--pysph-python`.

A code's lake at rest on the same lattice, for its stability alone (not a row; it reports the
fastest particle after `until`):

    python bench/cost_accuracy.py --worker '{"code": "pysph", "case": "still2d", "dx": 0.1, "until": 2.5, "threads": 2, "tmp": "/tmp"}'

ANUGA has a wheel (`python -m venv v && v/bin/pip install anuga`: 4.2 here, with numpy, scipy
and its mesher); it runs in that interpreter, `--anuga-python`, so neither package is
installed into the other's environment. Without it the ANUGA rows are left out.

Cases, each in a 20 m x 20 m box with walls that no wave reaches by the end time:

- ``gauss2d``: a radial Gaussian hump, H = 1 m, a = 0.01 m, w = 1 m, in the centre, t = 2.5 s
  (the case of issues 11 and 13). Error: the largest |h - h_ref| along four rays from the
  centre (0, 45, 90, 135 degrees, r = 0 ... 9.5 m), over the peak of the outgoing ring.
- ``dambreak2d``: a circular dam break, 1.0 m deep within r = 2.5 m, 0.5 m outside, t = 1 s:
  an outgoing bore and an inward rarefaction that has reached the centre. Error: the mean
  |h - h_ref| over the disk r < 9 m (a 0.1 m grid of points, so area-weighted) over the
  jump, 0.5 m: the L1 norm, since at a shock the largest error is O(jump) at any resolution.

The reference h_ref is `shallowsph.analysis.radial_shallow_water` (MUSCL-HLL finite volumes
in r, dr = 2.5 mm: 20 to 80 times finer than the finest run below; it is second order,
`tests/test_scheme.py`). Both codes are read through their own interpolation at the same
points: shallowsph's `depth_at` (kernel, Shepard) and ANUGA's `get_values(interpolation_points=)`
(linear over its triangles).

Each run is a fresh process (`--worker`), timed from building the scene to the end of the
run: for shallowsph `Scene`, `Simulation` and `run`; for ANUGA the mesh, the quantities, the
boundaries and `evolve` (its default flow algorithm, DE0; no output file). Both on the same
number of threads (`--threads`, default 2: ANUGA's OpenMP kernels, our rayon pool). The peak
resident memory of each process is reported too.

The "to reach" tables give, for the errors 5, 2 and 1 % and for each ANUGA row's own error,
each code's wall time to reach it, interpolated on its error-time line (log-log, between the
two rows around it; the first row's time if that row is already below, an upper bound), and
ANUGA's time over it; "-" where the code's rows do not reach it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve()
ROOT = HERE.parent.parent
BOX = 20.0
CENTRE = 10.0

CASES = {
    "gauss2d": dict(until=2.5, label="2D radial Gaussian (a = 0.01 m on 1 m, t = 2.5 s)",
                    metric="max error over 4 rays / wave peak"),
    "dambreak2d": dict(until=1.0, label="2D circular dam break (1.0 | 0.5 m, r = 2.5 m, t = 1 s)",
                       metric="L1 error over r < 9 m / jump"),
}

#: Our settings: preset -> dx [m] of the rows.
SHALLOWSPH = {
    "fast": [0.2, 0.15, 0.1, 0.07, 0.05],
    "balanced": [0.2, 0.15, 0.1, 0.07, 0.05],
    "accurate": [0.2, 0.15, 0.1, 0.07],
}
#: ANUGA: cells per side of `rectangular_cross_domain` (4 triangles per cell).
ANUGA = [50, 100, 200, 400]
#: PySPH: dx [m] of the rows (its 2D step costs about 20x ours per particle).
PYSPH = [0.2, 0.15, 0.1, 0.07]
PYSPH_VENV = ROOT / "bench" / ".venv-pysph" / "bin" / "python"
QUICK = dict(shallowsph=[0.2, 0.1], anuga=[50, 100], pysph=[0.2, 0.1])


def initial_surface(case, x, y):
    """The case's initial depth [m] at points (x, y) (arrays): plain numpy, for both codes."""
    r2 = (x - CENTRE) ** 2 + (y - CENTRE) ** 2
    if case == "still2d":   # a lake at rest: not a row, a check of a code's lattice (--worker)
        return np.ones_like(x)
    if case == "gauss2d":
        return 1.0 + 0.01 * np.exp(-r2)
    return np.where(r2 < 2.5**2, 1.0, 0.5)


def sample_points(case):
    """Where the error is measured: (M, 2) points, and their radii [m]."""
    if case == "gauss2d":
        s = np.linspace(0.0, 9.5, 381)
        pts = [np.column_stack([CENTRE + s * math.cos(a), CENTRE + s * math.sin(a)])
               for a in (0.0, 0.25 * math.pi, 0.5 * math.pi, 0.75 * math.pi)]
        pts = np.concatenate(pts)
    else:
        g = np.arange(CENTRE - 9.0, CENTRE + 9.0 + 1e-9, 0.1)
        x, y = np.meshgrid(g, g)
        pts = np.column_stack([x.ravel(), y.ravel()])
        pts = pts[np.hypot(pts[:, 0] - CENTRE, pts[:, 1] - CENTRE) < 9.0]
    return pts, np.hypot(pts[:, 0] - CENTRE, pts[:, 1] - CENTRE)


def _peak_rss_mib():
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _until(spec):
    """The run's end time [s]: the spec's own (a check's), or its case's."""
    return spec["until"] if "until" in spec else CASES[spec["case"]]["until"]


def worker_shallowsph(spec):
    import shallowsph as ss

    case, until = spec["case"], _until(spec)
    start = time.perf_counter()
    still = 0.5 if case == "dambreak2d" else 1.0
    scene = ss.Scene(lo=(0.0, 0.0), hi=(BOX, BOX), dx=spec["dx"], depth=still,
                     eta=lambda p: initial_surface(case, p[:, 0], p[:, 1]) - still)
    sim = ss.Simulation(scene, preset=spec["preset"], threads=spec["threads"])
    sim.run(until=until)
    seconds = time.perf_counter() - start
    pts, _ = sample_points(case)
    return dict(seconds=seconds, size=len(sim), steps=sim.steps, time=sim.time,
                depth=sim.depth_at(pts).tolist(), rss_mib=_peak_rss_mib(),
                max_speed=float(np.linalg.norm(sim.particles()["velocity"], axis=1).max()))


def worker_anuga(spec):
    os.chdir(spec["tmp"])  # ANUGA may write small files next to it
    import anuga

    anuga.set_omp_num_threads(spec["threads"], verbose=False)
    case, until, m = spec["case"], CASES[spec["case"]]["until"], spec["cells"]
    start = time.perf_counter()
    domain = anuga.rectangular_cross_domain(m, m, len1=BOX, len2=BOX)
    domain.set_store(False)
    domain.set_quantity("elevation", 0.0)
    domain.set_quantity("stage", lambda x, y: initial_surface(case, x, y))
    wall = anuga.Reflective_boundary(domain)
    domain.set_boundary({"left": wall, "right": wall, "top": wall, "bottom": wall})
    for _ in domain.evolve(yieldstep=until, finaltime=until):
        pass
    steps = int(domain.number_of_steps)
    seconds = time.perf_counter() - start
    pts, _ = sample_points(case)
    stage = domain.get_quantity("stage").get_values(interpolation_points=pts)
    return dict(seconds=seconds, size=len(domain), steps=steps, time=float(domain.get_time()),
                depth=np.asarray(stage, dtype=float).tolist(), rss_mib=_peak_rss_mib(),
                algorithm=domain.get_flow_algorithm())


def worker_pysph(spec):
    """PySPH's shallow-water scheme as its own 2D example, cylindrical_dambreak, runs it
    (Rodriguez-Paz & Bonet 2005: cubic spline, h = 1.5 dx, summation depth with a variable h
    by Newton-Raphson, Lax-Friedrichs stabilisation, its SWEIntegrator, CFL 0.3), with the
    example's equations and solver, on the case's square lattice. The box is periodic, which
    for these centred, mirror-symmetric cases is the walled box of the other codes (the
    solution is even about the centre, so a period of 20 m makes it even about the sides).
    Its stabilisation is called directly (PySPH-LF, bench/pysph_compare.py: the same results,
    and it compiles with OpenMP). The depth is read with PySPH's Shepard interpolator and the
    same kernel. Run inside the PySPH venv (`python bench/pysph_compare.py --install-only`)."""
    os.chdir(spec["tmp"])
    sys.path.insert(0, str(HERE.parent))
    import pysph.examples.shallow_water.cylindrical_dambreak as example
    from pysph.base.kernels import CubicSpline
    from pysph.base.nnps import DomainManager
    from pysph.base.utils import get_particle_array_swe
    from pysph.sph.equation import Group
    from pysph.sph.swe.basic import SWEOS, CorrectionFactorVariableSmoothingLength, SummationDensity
    from pysph.tools.interpolator import Interpolator
    from pysph.tools.sph_evaluator import SPHEvaluator

    from pysph_compare import lf_acceleration

    example.ParticleAcceleration = lf_acceleration(spec["tmp"])
    case, dx, until = spec["case"], spec["dx"], _until(spec)
    rho_w, hdx, kernel = 1000.0, 1.5, CubicSpline(dim=2)

    def domain():
        return DomainManager(xmin=0.0, xmax=BOX, ymin=0.0, ymax=BOX, periodic_in_x=True,
                             periodic_in_y=True)

    def evaluate(pa, *equations):
        SPHEvaluator([pa], [Group(equations=list(equations))], dim=2, kernel=kernel,
                     domain_manager=domain()).evaluate()

    class Case(example.CylindricalDamBreak):
        def create_domain(self):
            return domain()

        def create_particles(self):
            side = int(round(BOX / dx))
            g = (np.arange(side) + 0.5) * (BOX / side)
            x, y = (a.ravel() for a in np.meshgrid(g, g))
            dw = initial_surface(case, x, y)
            h = np.full_like(x, hdx * BOX / side)
            pa = get_particle_array_swe(x=x, y=y, m=dw * rho_w * (BOX / side) ** 2,
                                        rho=dw * rho_w, rho0=dw * rho_w, h=h, h0=h.copy(),
                                        name="fluid")
            # The masses that make PySPH's own summation give the initial depth: on this
            # lattice the cubic spline at h = 1.5 dx sums to 1.003 of it, an offset three
            # times the wave's height at 2.5 s.
            real = slice(0, pa.num_real_particles)
            for _ in range(2):
                evaluate(pa, SummationDensity(dest="fluid", sources=["fluid"]))
                pa.m[real] *= pa.rho0[real] / pa.summation_rho[real]
            evaluate(pa, CorrectionFactorVariableSmoothingLength(dest="fluid", sources=["fluid"]),
                     SWEOS(dest="fluid"))
            return [pa]

        def create_solver(self):
            solver = super().create_solver()
            solver.set_final_time(until)
            solver.set_output_at_times([])
            return solver

    start = time.perf_counter()
    app = Case()
    app.setup(["--disable-output", "-q", "-d", spec["tmp"], "--logfile",
               os.path.join(spec["tmp"], "log"), "--tf", repr(until),
               "--openmp" if spec["threads"] > 1 else "--no-openmp"])
    app.solver.solve(False)
    seconds = time.perf_counter() - start
    pa = app.particles[0]
    pts, _ = sample_points(case)
    depth = Interpolator([pa], x=pts[:, 0], y=pts[:, 1], kernel=kernel,
                         domain_manager=domain(), method="shepard").interpolate("dw")
    real = slice(0, pa.num_real_particles)
    return dict(seconds=seconds, size=int(pa.num_real_particles), steps=app.solver.count,
                time=float(app.solver.t), depth=np.asarray(depth, dtype=float).tolist(),
                rss_mib=_peak_rss_mib(), max_speed=float(np.hypot(pa.u[real], pa.v[real]).max()))


_REFERENCE = {}


def reference(case):
    """h_ref at the case's sample points (and the Gaussian's wave peak)."""
    if case not in _REFERENCE:
        import shallowsph as ss

        r_ref, h_ref, _ = ss.analysis.radial_shallow_water(
            lambda r: initial_surface(case, CENTRE + r, CENTRE + 0.0 * r),
            until=CASES[case]["until"], r_max=12.0, dr=2.5e-3)
        _, radius = sample_points(case)
        peak = float(np.max(h_ref[r_ref > 2.0]) - 1.0)
        _REFERENCE[case] = (np.interp(radius, r_ref, h_ref), peak)
    return _REFERENCE[case]


def error(case, depth):
    h_ref, peak = reference(case)
    diff = np.abs(np.asarray(depth) - h_ref)
    if not np.all(np.isfinite(diff)):
        return float("nan")
    if case == "gauss2d":
        return float(diff.max()) / peak
    return float(diff.mean()) / 0.5


def run_worker(python, spec):
    env = dict(os.environ, OMP_NUM_THREADS=str(spec["threads"]))   # PySPH's OpenMP loops
    out = subprocess.run([python, str(HERE), "--worker", json.dumps(spec)], capture_output=True,
                         text=True, env=env)
    if out.returncode != 0:
        tail = out.stderr.strip().splitlines()[-3:]
        return dict(failed=" | ".join(tail) or f"exit {out.returncode}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def time_to_reach(rows, target):
    """Wall time at which the code's error-time line (log-log, rows by time) first reaches
    `target`: interpolated between the two rows around it, or the first row's own time if
    that is already below (an upper bound); None if no row reaches it."""
    pts = sorted((r["seconds"], r["error"]) for r in rows if r.get("error") == r.get("error"))
    for k, (t1, e1) in enumerate(pts):
        if e1 <= target:
            if k == 0:
                return t1
            t0, e0 = pts[k - 1]
            f = math.log(e0 / target) / math.log(e0 / e1)
            return math.exp(math.log(t0) + f * math.log(t1 / t0))
    return None


def figure(results, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = [c for c in CASES if c in results]
    fig, axes = plt.subplots(1, len(cases), figsize=(6.0 * len(cases), 4.6), squeeze=False)
    for ax, case in zip(axes[0], cases):
        for code, rows in results[case].items():
            ok = [r for r in rows if "error" in r and r["error"] == r["error"]]
            if not ok:
                continue
            ax.loglog([r["seconds"] for r in ok], [100 * r["error"] for r in ok], "o-",
                      label=code)
            for r in ok:
                ax.annotate(r["resolution"], (r["seconds"], 100 * r["error"]), fontsize=7,
                            textcoords="offset points", xytext=(3, 3))
        ax.set_xlabel("wall time [s] (2 threads)")
        ax.set_ylabel(f"error [%]: {CASES[case]['metric']}")
        ax.set_title(CASES[case]["label"], fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def table(results):
    lines = []
    for case, codes in results.items():
        lines.append(f"\n{CASES[case]['label']}; error = {CASES[case]['metric']}\n")
        lines.append("| code | resolution | size | steps | wall [s] | error [%] | peak RSS [MiB] |")
        lines.append("| --- | --- | --- | --- | --- | --- | --- |")
        for code, rows in codes.items():
            for r in rows:
                if "failed" in r:
                    lines.append(f"| {code} | {r['resolution']} | | | | failed: {r['failed']} | |")
                    continue
                lines.append(f"| {code} | {r['resolution']} | {r['size']} | {r['steps']} | "
                             f"{r['seconds']:.2f} | {100 * r['error']:.2f} | {r['rss_mib']:.0f} |")
        anuga_rows = codes.get("ANUGA")
        if anuga_rows:
            lines.append("")
            lines.append("| to reach | ANUGA [s] | " + " | ".join(
                f"{c} [s] (ANUGA / it)" for c in codes if c != "ANUGA") + " |")
            lines.append("| --- | --- | " + " | ".join("---" for c in codes if c != "ANUGA") + " |")
            targets = sorted({0.05, 0.02, 0.01} | {r["error"] for r in anuga_rows
                                                     if r.get("error") == r.get("error")},
                             reverse=True)
            for target in targets:
                ta = time_to_reach(anuga_rows, target)
                cells = []
                for c, rows in codes.items():
                    if c == "ANUGA":
                        continue
                    t = time_to_reach(rows, target)
                    if t is None:
                        cells.append("-")
                    elif ta is None:
                        cells.append(f"{t:.1f} (ANUGA does not reach it)")
                    else:
                        cells.append(f"{t:.1f} ({ta / t:.2g}x)")
                lines.append(f"| {100 * target:.3g} % | "
                             f"{'-' if ta is None else f'{ta:.1f}'} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--codes", default="shallowsph,anuga,pysph")
    parser.add_argument("--presets", default=",".join(SHALLOWSPH))
    parser.add_argument("--anuga-python", help="an interpreter with anuga installed")
    parser.add_argument("--pysph-python", default=str(PYSPH_VENV) if PYSPH_VENV.exists() else None,
                        help="an interpreter with pysph (default: bench/.venv-pysph, which "
                             "`python bench/pysph_compare.py --install-only` makes)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="the two coarsest rows of each")
    parser.add_argument("--json", help="write the rows here")
    parser.add_argument("--figure", help="write the error-time figure here (png)")
    args = parser.parse_args(argv)

    if args.worker:
        spec = json.loads(args.worker)
        workers = dict(anuga=worker_anuga, pysph=worker_pysph, shallowsph=worker_shallowsph)
        out = workers[spec["code"]](spec)
        print(json.dumps(out))
        return

    import tempfile

    codes = args.codes.split(",")
    if "anuga" in codes and not args.anuga_python:
        print("no --anuga-python: the ANUGA rows are left out", file=sys.stderr)
        codes.remove("anuga")
    if "pysph" in codes and not args.pysph_python:
        print("no --pysph-python: the PySPH rows are left out", file=sys.stderr)
        codes.remove("pysph")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in args.cases.split(","):
            results[case] = {}
            jobs = []
            if "shallowsph" in codes:
                for preset in args.presets.split(","):
                    dxs = QUICK["shallowsph"] if args.quick else SHALLOWSPH[preset]
                    jobs += [(f"shallowsph {preset}", f"dx {dx:g}", sys.executable,
                              dict(code="shallowsph", case=case, preset=preset, dx=dx,
                                   threads=args.threads)) for dx in dxs]
            if "anuga" in codes:
                cells = QUICK["anuga"] if args.quick else ANUGA
                jobs += [("ANUGA", f"{4 * m * m // 1000}k tri", args.anuga_python,
                          dict(code="anuga", case=case, cells=m, threads=args.threads, tmp=tmp))
                         for m in cells]
            if "pysph" in codes:
                dxs = QUICK["pysph"] if args.quick else PYSPH
                jobs += [("PySPH", f"dx {dx:g}", args.pysph_python,
                          dict(code="pysph", case=case, dx=dx, threads=args.threads, tmp=tmp))
                         for dx in dxs]
                # PySPH generates and compiles its step on a first run (cached in
                # ~/.pysph): an untimed short run makes sure no timed row includes that.
                run_worker(args.pysph_python, dict(code="pysph", case=case, dx=0.5, until=0.01,
                                                   threads=args.threads, tmp=tmp))
            for code, resolution, python, spec in jobs:
                row = run_worker(python, spec)
                row.update(resolution=resolution)
                if "failed" not in row:
                    row["error"] = error(case, row.pop("depth"))
                    print(f"{case:11s} {code:22s} {resolution:10s} {row['size']:7d} "
                          f"{row['seconds']:8.2f} s  error {100 * row['error']:6.2f} %",
                          flush=True)
                else:
                    print(f"{case:11s} {code:22s} {resolution:10s} failed: {row['failed']}",
                          flush=True)
                results[case].setdefault(code, []).append(row)
    print(table(results))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(results, indent=1))
    if args.figure:
        figure(results, args.figure)


if __name__ == "__main__":
    main()
