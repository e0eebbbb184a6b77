"""Energy of waves at a moving shoreline: the closed beach basin of tests/test_coast.py
against the well-balanced finite-volume reference (tests/fv1d.py).

A closed basin 16 m long, 0.5 m deep, a 1:10 beach from x = 8 m, a 1 cm Gaussian hump at
x = 3 m, no layers, no forcing. Every `--every` seconds it prints, for each run, the change
of the total energy sum m (|v|^2 / 2 + g (A / 2 + z_b)) [1e-4 m^3/s^2 per unit density and
width] and the wave energy over its start (``Simulation.diagnostics``; for the grid, the same
sums over its wet cells). The total energy of a closed basin can only fall; the wave energy,
a quadratic form in the surface's rise above the level, is not an invariant where water
stands above the still shoreline (the grid's reaches 1.9x its start during the first runup).

    python bench/shoreline_energy.py                      # default, 1D, dx 0.02, to 80 s
    python bench/shoreline_energy.py --dx 0.01 --until 100
    python bench/shoreline_energy.py --dim 2 --dx 0.04 --until 60
    python bench/shoreline_energy.py --option pressure=symmetric

Numbers and what they mean: docs/coast.md, "Not done yet".
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import shallowsph as ss

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import fv1d  # noqa: E402

LEVEL, SLOPE_FROM, SLOPE, HUMP = 0.5, 8.0, 10.0, 0.01
GRAVITY = 9.81


def bed(x):
    return np.maximum(0.0, (x - SLOPE_FROM) / SLOPE)


def hump(x):
    return HUMP * np.exp(-((x - 3.0) / 1.0) ** 2)


def scene(dim: int, dx: float) -> ss.Scene:
    sides = {"x-": "wall", "x+": "wall"}
    lo, hi = (0.0,), (16.0,)
    if dim == 2:
        lo, hi = (0.0, 0.0), (16.0, 0.4)
        sides.update({"y-": "periodic", "y+": "periodic"})
    return ss.Scene(lo=lo, hi=hi, dx=dx, bed=lambda p: bed(p[:, 0]), level=LEVEL,
                    eta=lambda p: hump(p[:, 0]), boundaries=sides)


def sph(dim, dx, until, every, options):
    sim = ss.Simulation(scene(dim, dx), **options)
    d0 = sim.diagnostics()
    rows = []
    for t in np.arange(every, until + 1e-9, every):
        try:
            sim.run(until=float(t))
        except ss.ShallowSphError as error:  # a diverged run is a result too
            rows.append((t, float("nan"), float("nan"), type(error).__name__))
            break
        d = sim.diagnostics()
        rows.append((t, d["energy"] - d0["energy"], d["wave_energy"] / d0["wave_energy"], ""))
    return rows


def grid(cells, until, every):
    marks = list(np.arange(0.0, until + 1e-9, every))
    out = {}

    def record(t, s):
        if marks and t >= marks[0] - 1e-12:
            mark = marks.pop(0)
            wet = s.h > 1e-8
            u = np.where(wet, s.hu / np.maximum(s.h, 1e-300), 0.0)
            rise = s.h + s.z - LEVEL
            wave = np.sum(s.dx * 0.5 * np.where(wet, s.h * u**2 + GRAVITY * rise**2, 0.0))
            energy = np.sum(s.dx * (0.5 * s.h * u**2 + GRAVITY * s.h * (s.z + 0.5 * s.h)))
            out[round(mark, 6)] = (energy, wave)

    fv1d.solve((0.0, 16.0, cells), bed, lambda x: np.maximum(LEVEL + hump(x) - bed(x), 0.0),
               None, until + every / 2, callback=record)
    e0, w0 = out[0.0]
    return [(t, e - e0, w / w0, "") for t, (e, w) in sorted(out.items()) if t > 0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--dim", type=int, default=1, choices=(1, 2))
    parser.add_argument("--dx", type=float, default=0.02)
    parser.add_argument("--until", type=float, default=80.0)
    parser.add_argument("--every", type=float, default=10.0)
    parser.add_argument("--cells", type=int, default=1600, help="grid cells of the reference")
    parser.add_argument("--option", action="append", default=[],
                        help="a Simulation keyword, NAME=VALUE (repeatable)")
    args = parser.parse_args()
    options = dict(o.split("=", 1) for o in args.option)
    start = time.perf_counter()
    ours = sph(args.dim, args.dx, args.until, args.every, options)
    took = time.perf_counter() - start
    reference = grid(args.cells, args.until, args.every)
    print(f"closed 1:10 beach basin, {args.dim}D, dx {args.dx}, options {options or 'default'}"
          f" ({took:.0f} s); grid: {args.cells} cells")
    print("   t [s] | SPH dE [1e-4]  W/W0 | grid dE [1e-4]  W/W0")
    for (t, de, w, note), (_, ge, gw, _) in zip(ours, reference):
        print(f"  {t:6.1f} | {de * 1e4:+12.2f} {w:6.2f} | {ge * 1e4:+13.2f} {gw:6.2f} {note}")


if __name__ == "__main__":
    main()
