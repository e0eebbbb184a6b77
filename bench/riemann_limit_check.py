"""Checks bench/riemann_limit.c against shallowsph: the tight C step must be the engine's step.

    python bench/riemann_limit_check.py            # three scenes, 1 and 10 steps (a few seconds)
    python bench/riemann_limit_check.py --steps 1 10 50

Builds riemann_limit.c with its own build line into a temporary folder, makes each scene with
the package's default options (asserted to be the ones the C step implements), hands the
initial particles (``sim.particles()``: position, velocity, depth, volume, smoothing length)
to ``riemann_limit check``, which evaluates the rates at t = 0 as the engine does when a
Simulation is made and takes K steps with the engine's own adaptive dt, and compares the
states after ``sim.run(steps=K)``. Near-round-off agreement everywhere (walls included: the C
step mirrors the wall images as the engine does) shows the C step does the same arithmetic.

The scenes: the bench scene (bench/run.py's: 30 x 30, dx = 1, walls, depth 1 + 0.1 m bump);
a flow that exercises every term (non-square walled box, dx = 0.5, a steep 0.3 m bump that
fires the shock sensor, a rotating and diverging velocity that stretches the particles so
their smoothing lengths grow, the minmod limiter, the blend of the two pressure forms); and a
1D bump with a current. Exit status 1 if any relative difference exceeds --tolerance.
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

import shallowsph as ss

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE / "riemann_limit.c"

#: What riemann_limit.c implements: the default options of a scene without layers or bed.
#: (The Riemann scheme has no artificial viscosity: the viscosity options do not reach it.)
EXPECTED = dict(formulation="riemann", pressure="blended", kernel="wendland_c2",
                smoothing_length="fixed", precision="float64")


def build(directory: pathlib.Path) -> pathlib.Path:
    exe = directory / "riemann_limit"
    subprocess.run(["gcc", "-O3", "-march=native", "-fopenmp", "-o", str(exe), str(SOURCE), "-lm"],
                   check=True)
    return exe


def scenes():
    def bench(p):
        c = 15.0
        return 0.1 * np.exp(-np.sum((p - c) ** 2, axis=1) / 25.0)

    def steep(p):
        return 0.3 * np.exp(-((p[:, 0] - 6.0) ** 2 + (p[:, 1] - 5.5) ** 2) / 2.0)

    def swirl(p):
        x, y = p[:, 0] - 6.0, p[:, 1] - 5.0
        return np.stack([0.2 * x / 6.0 - 0.3 * y / 5.0 + 0.1 * np.sin(p[:, 1]),
                         0.3 * x / 6.0 + 0.15 * y / 5.0 + 0.05 * np.cos(2 * p[:, 0])], axis=1)

    def bump1d(p):
        return 0.2 * np.exp(-((p[:, 0] - 40.0) / 3.0) ** 2)

    def current1d(p):
        return 0.1 * np.sin(p[:, :1] / 7.0)

    yield "bench 2D 30x30, dx 1", ss.Scene(lo=(0.0, 0.0), hi=(30.0, 30.0), dx=1.0, depth=1.0, eta=bench)
    yield "flow 2D 24x20, dx 0.5", ss.Scene(lo=(0.0, 0.0), hi=(12.0, 10.0), dx=0.5, depth=0.8, eta=steep,
                                           velocity=swirl)
    yield "1D 200, dx 0.4", ss.Scene(lo=(0.0,), hi=(80.0,), dx=0.4, depth=1.0, eta=bump1d, velocity=current1d)


def write_input(path, sim, scene):
    p = sim.particles()
    o = sim.user_options
    for key, value in EXPECTED.items():
        if o[key] != value:
            raise SystemExit(f"the default {key} is {o[key]!r}, riemann_limit.c implements {value!r}")
    if scene.bed is not None or scene.layers or any(k != "wall" for k in scene.boundaries.values()):
        raise SystemExit("riemann_limit.c has walls only: no bed, layers or periodic sides")
    dim = sim.dim
    lo = list(scene.box_lo) + [0.0] * (2 - dim)
    hi = list(scene.box_hi) + [0.0] * (2 - dim)
    header = np.zeros(16)
    header[:11] = [dim, len(p["depth"]), scene.gravity, o["cfl"], o["smoothing"], o["background_depth"],
                   *lo, *hi, o["shifting"]]
    with open(path, "wb") as f:
        for a in (header, p["position"], p["velocity"], p["depth"], p["volume"],
                  p["smoothing_length"]):
            f.write(np.ascontiguousarray(a, dtype="<f8").tobytes())
    return p


def read_output(path, n, dim):
    data = np.fromfile(path, dtype="<f8")
    t, steps, next_dt, bad = data[:4]
    rest = data[4:]
    out = dict(time=t, steps=steps, next_dt=next_dt, bad=bad)
    out["position"] = rest[: n * dim].reshape(n, dim)
    out["velocity"] = rest[n * dim: 2 * n * dim].reshape(n, dim)
    for i, key in enumerate(("depth", "volume", "smoothing_length")):
        out[key] = rest[2 * n * dim + i * n: 2 * n * dim + (i + 1) * n]
    return out


def compare(engine, c, initial, wall_band, lo, hi):
    """Largest differences, relative to each field's scale (what the steps changed)."""
    x = engine["position"]
    near = np.zeros(len(x), bool)
    for a in range(x.shape[1]):
        near |= (x[:, a] - lo[a] < wall_band) | (hi[a] - x[:, a] < wall_band)
    scales = dict(
        position=np.max(np.abs(x - initial["position"])),          # the displacement
        velocity=np.max(np.abs(engine["velocity"])),
        depth=np.max(np.abs(engine["depth"] - initial["depth"])),  # the depth change
        smoothing_length=np.max(engine["smoothing_length"]),
    )
    rows = {}
    for key, scale in scales.items():
        d = np.abs(np.asarray(c[key]) - np.asarray(engine[key]))
        if d.ndim == 2:
            d = d.max(axis=1)
        rows[key] = (d[~near].max(initial=0.0) / scale, d[near].max(initial=0.0) / scale)
    grown = int(np.sum(engine["smoothing_length"] > initial["smoothing_length"]))
    return rows, grown, int(near.sum())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", nargs="+", type=int, default=[1, 10])
    parser.add_argument("--tolerance", type=float, default=1e-10)
    args = parser.parse_args()
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        exe = build(tmp)
        for name, scene in scenes():
            for k in args.steps:
                sim = ss.Simulation(scene)
                initial = write_input(tmp / "in.bin", sim, scene)
                subprocess.run([str(exe), "check", str(tmp / "in.bin"), str(tmp / "out.bin"), str(k)], check=True)
                sim.run(steps=k)
                engine = sim.particles()
                c = read_output(tmp / "out.bin", len(sim), sim.dim)
                band = 2.0 * 2.0 * float(np.max(engine["smoothing_length"]))  # two kernel supports
                rows, grown, near = compare(engine, c, initial, band, scene.box_lo, scene.box_hi)
                dt_rel = abs(c["time"] - sim.time) / sim.time
                ndt_rel = abs(c["next_dt"] - sim.next_dt) / sim.next_dt
                print(f"{name}, {k} step(s): N = {len(sim)} ({near} within two supports of a wall), "
                      f"t = {sim.time:.6g} s, {grown} smoothing lengths grew; time rel. diff {dt_rel:.1e}, "
                      f"next dt {ndt_rel:.1e}{', C state NOT FINITE' if c['bad'] else ''}")
                print("    max |C - engine| / scale     interior   at walls")
                for key, (inner, wall) in rows.items():
                    print(f"    {key:28s} {inner:9.1e} {wall:9.1e}")
                    worst = max(worst, inner, wall)
                worst = max(worst, dt_rel, ndt_rel, float(c["bad"]))
    print(f"largest relative difference {worst:.1e} (tolerance {args.tolerance:.0e}): "
          f"{'agrees' if worst <= args.tolerance else 'DISAGREES'}")
    return 0 if worst <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
