"""A steep regular wave's runup in a 1D flume over long runs, against a finite-volume reference.

A flume 0.5 m deep, a regular wave (``--amplitude``, default a = 5 cm, T = 3 s: a/H = 0.1)
from a maker 4 m wide at x-, a 1:10 beach from x = 8 m (the still shoreline at 13 m),
dx = 0.02, the far end a wall at ``--end`` (16 m: beyond the runup; 14 m: 10 cm above the
level, within its reach). Every 0.05 s it samples the water above x = 12.5 m (the swash
zone: the beach from half a metre below the still shoreline), the front read by volume (the
x beyond which 1e-3 m^2 of water lies, a twentieth of a lattice particle's at the still
depth) and the domain's water; it prints them per 10 s window, with the reference's beside
them under ``--reference``: tests/fv1d.py (well-balanced second-order finite volumes with
wetting and drying) on the same flume from x = 0, its left end a characteristic boundary
that sends the maker's target wave in and lets the rest out, at ``--fv-cells`` cells (1600:
dx 0.01; 3200 gives the same water above 12.5 m to three digits). At the end (or where the
run stops) it lists the dozen particles highest up the beach.

    python bench/runup_flume_1d.py --reference                 # end at 16 m, 120 s (~3 min)
    python bench/runup_flume_1d.py --reference --option overlap=0
    python bench/runup_flume_1d.py --end 14

Results (docs/coast.md, "Water the swash packs", 2026-12-25): the reference keeps
0.028-0.030 m^2 above 12.5 m from 20 s on. Without the overlap relaxation the SPH run held
1.2-1.6 times that to 40 s, then 0.13 times at 40-50 s and none from 70 s: its front stood
as a cliff of packed particles (their concentration 4-6) that receded to 11 m. With it
(the default) 0.91-1.28 times over the 120 s (0.92-1.36 with the bed written (x - 8) / 10:
the swash is chaotic). With the end at 14 m the run diverges (at 28.5 s with the
relaxation, 16.1 s without): a film stands at the wall.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import shallowsph as ss
from runup_flume_2d import simulation_options

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import fv1d  # noqa: E402

DEPTH, PERIOD, BEACH, SLOPE, DX = 0.5, 3.0, 8.0, 0.1, 0.02
SWASH = 12.5        # the swash zone starts here [m]
FRONT_WATER = 1e-3  # the front by volume: the x beyond which this much water lies [m^2]
SAMPLE = 0.05       # [s]


def bed(x):
    return np.maximum(0.0, (x - BEACH) * SLOPE)


def front_by_volume(x, water):
    """The x beyond which FRONT_WATER of the water lies (water per particle or cell)."""
    order = np.argsort(x)[::-1]
    beyond = np.cumsum(water[order])
    k = int(np.searchsorted(beyond, FRONT_WATER))
    return float(x[order][min(k, len(x) - 1)])


def run_sph(end, until, amplitude, options):
    wave = ss.RegularWave(amplitude=amplitude, period=PERIOD)
    scene = ss.Scene(lo=(0.0,), hi=(end,), dx=DX, bed=lambda p: bed(p[:, 0]), level=DEPTH,
                     boundaries={"x-": ss.AbsorbingLayer(width=4.0, incident=wave),
                                 "x+": "wall"})
    sim = ss.Simulation(scene, **options)
    records, stopped = [], None
    for t in np.arange(SAMPLE, until + 1e-9, SAMPLE):
        try:
            sim.run(until=float(t))
        except ss.ShallowSphError as error:
            stopped = f"stopped at {sim.time:.2f} s: {type(error).__name__}: {str(error)[:160]}"
            break
        p = sim.particles()
        x, water = p["position"][:, 0], p["volume"]
        inside = (x >= 0.0) & (x <= end)
        records.append((sim.time, water[x > SWASH].sum(), front_by_volume(x, water),
                        water[inside].sum()))
    return np.array(records), sim, stopped


def run_reference(end, until, amplitude, cells):
    c, w = np.sqrt(9.81 * DEPTH), 2 * np.pi / PERIOD
    ramp = 2.0 * PERIOD  # ss.RegularWave's default

    def inflow(t):
        r = 1.0 if t >= ramp else 0.5 * (1.0 - np.cos(np.pi * t / ramp))
        eta = r * amplitude * np.cos(w * t)  # the maker's target at its inner edge x = 0
        return DEPTH + eta, c * eta / DEPTH

    due = [0.0]

    def sample(t, s):
        if t + 1e-12 >= due[0]:
            due[0] += SAMPLE
            water = s.h * s.dx
            return (t, water[s.x > SWASH].sum(), front_by_volume(s.x, water), water.sum())

    solution = fv1d.solve((0.0, end, cells), bed, lambda x: np.maximum(0.0, DEPTH - bed(x)),
                          None, until, inflow=inflow, callback=sample)
    return np.array(solution.records)


def windows(records, until):
    out = []
    for lo in np.arange(0.0, until - 1e-9, 10.0):
        k = (records[:, 0] >= lo) & (records[:, 0] < lo + 10.0)
        out.append(records[k].mean(axis=0) if k.any() else np.full(4, np.nan))
    return np.array(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--until", type=float, default=120.0)
    parser.add_argument("--end", type=float, default=16.0, help="the far wall's x [m]")
    parser.add_argument("--amplitude", type=float, default=0.05, help="wave amplitude [m]")
    parser.add_argument("--reference", action="store_true", help="run the FV reference too")
    parser.add_argument("--fv-cells", type=int, default=1600)
    parser.add_argument("--option", action="append", default=[], metavar="K=V",
                        help="a Simulation option (a number, or None)")
    args = parser.parse_args()
    start = time.perf_counter()
    sph, sim, stopped = run_sph(args.end, args.until, args.amplitude,
                                simulation_options(args.option))
    wall = time.perf_counter() - start
    ref = run_reference(args.end, args.until, args.amplitude, args.fv_cells) \
        if args.reference else None
    print(f"SPH {len(sim)} particles, {wall:.0f} s wall" + (f"; {stopped}" if stopped else ""))
    print("window [s] | water above 12.5 m [m^2] (SPH / FV / ratio) | front by volume [m] "
          "(SPH / FV) | domain's water [m^2] (SPH / FV)")
    s = windows(sph, args.until)
    f = windows(ref, args.until) if ref is not None else np.full_like(s, np.nan)
    for i, lo in enumerate(np.arange(0.0, args.until - 1e-9, 10.0)):
        print(f"{lo:5.0f}-{lo + 10:3.0f} | {s[i, 1]:.4f} {f[i, 1]:.4f} {s[i, 1] / f[i, 1]:5.2f} | "
              f"{s[i, 2]:6.2f} {f[i, 2]:6.2f} | {s[i, 3]:.4f} {f[i, 3]:.4f}")
    p = sim.particles()
    print("the highest particles: x [m], depth [m], surface above the level [m], u [m/s], "
          "water [m^2], h [m]")
    for i in np.argsort(p["position"][:, 0])[-12:]:
        print(f"{p['position'][i, 0]:8.3f} {p['depth'][i]:8.4f} "
              f"{p['depth'][i] + p['bed'][i] - DEPTH:+8.4f} {p['velocity'][i, 0]:+7.3f} "
              f"{p['volume'][i]:9.2e} {p['smoothing_length'][i]:6.3f}")


if __name__ == "__main__":
    main()
