"""A 2D wave tank over a long run (issue 12: "no growth of the layers' noise" over many
wave periods): an oblique regular wave sent by a generating layer across a channel periodic
in y into an absorbing layer, both one wavelength wide, as in bench/oblique_reflection.py.

    python bench/tank_long_run.py                                  # 30 degrees, 1000 periods
    python bench/tank_long_run.py --periods 200 --every 20 --theta 45
    python bench/tank_long_run.py --periods 10000 --every 250 --checkpoint run.npz   # resumable
    python bench/tank_long_run.py --checkpoint run.npz --arrangement   # its particles' spacing

With ``--checkpoint`` the run is saved after every row (the rows with it, beside it as
``.json``), and started again with the same command it resumes from there, bitwise as if it
had never stopped: a run longer than one sitting is made in pieces.

Every ``--every`` periods the surface is recorded on the 21 x 8 gauges for one period and
fitted with the channel's plane waves: the incident amplitude (over the target), the
reflection, and the residual no plane wave explains, which is where the layers' noise would
show if it grew; the wave energy and water volume in the physical domain at the record's
end; and the particles' mean velocity along the channel in the maker, the domain and the
absorbing layer over the record (a mean current the absorbed waves' momentum drives). Prints a table and writes docs/data/tank_long_run.json.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

import shallowsph as ss
from oblique_reflection import A, C, H, LAM, PERIOD, ROOT, separate_plane_waves


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--theta", type=float, default=30.0, help="angle of incidence [deg]")
    parser.add_argument("--dx", type=float, default=0.5, help="particle spacing [m] (L / 25)")
    parser.add_argument("--periods", type=int, default=1000, help="run length [periods]")
    parser.add_argument("--every", type=int, default=50, help="fit interval [periods]")
    parser.add_argument("--amplitude", type=float, default=A, help="wave amplitude [m]")
    parser.add_argument("--drift", type=float, default=None,
                        help="the layers' drift sink share (default: its default; 0: none)")
    parser.add_argument("--shifting", type=float, default=None,
                        help="particle shifting's coefficient (default: its default; 0: none)")
    parser.add_argument("--threads", type=int, default=None,
                        help="worker threads (default: all cores)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "data" / "tank_long_run.json")
    parser.add_argument("--checkpoint", type=Path, default=None,
                        help="save the run here after every row, and resume from it if it exists")
    parser.add_argument("--arrangement", action="store_true",
                        help="print the nearest-neighbour spacing of the particles across the "
                             "channel (of the checkpoint, or of the run's start) and stop")
    args = parser.parse_args()
    form = {} if args.drift is None else dict(drift=args.drift)
    theta = math.radians(args.theta)
    ly = LAM / math.sin(theta) if args.theta else LAM
    wave = ss.RegularWave(amplitude=args.amplitude, period=PERIOD, direction=theta)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3 * LAM, ly), dx=args.dx, depth=H,
                     boundaries={"x-": ss.AbsorbingLayer(width=LAM, incident=wave, **form),
                                 "x+": ss.AbsorbingLayer(width=LAM, **form),
                                 "y-": "periodic", "y+": "periodic"})
    rows = []
    saved = args.checkpoint.with_suffix(".rows.json") if args.checkpoint else None
    if args.checkpoint and args.checkpoint.exists():
        threads = {} if args.threads is None else dict(threads=args.threads)
        sim = ss.Simulation.load(args.checkpoint, scene, **threads)
        rows = json.loads(saved.read_text())["rows"]
        print(f"resumed {args.checkpoint} at t = {sim.time:.1f} s ({len(rows)} rows)", flush=True)
    else:
        shift = {} if args.shifting is None else dict(shifting=args.shifting)
        sim = ss.Simulation(scene, threads=args.threads, **shift)
    if args.arrangement:
        arrangement(sim, ly, args.dx)
        return
    xs = np.linspace(0.5, 2.5, 21) * LAM
    ys = (np.arange(8) + 0.5) / 8 * ly
    points = np.array([[x, y] for y in ys for x in xs])
    per = 20
    start = 2 * PERIOD + 5.5 * LAM / (C * math.cos(theta)) + 2 * PERIOD
    first = math.ceil(start / PERIOD)
    wall = time.perf_counter() - (rows[-1]["wall"] if rows else 0.0)
    print(f"{'period':>7} {'a_I/a':>8} {'R %':>7} {'other %':>8} {'resid %':>8} "
          f"{'wave energy [J/rho]':>19} {'volume [m^3]':>15} {'mean v_y maker/domain/absorber [m/s]':>38} "
          f"{'wall s':>7}", flush=True)
    for n in range(first, args.periods + 1, args.every):
        if rows and n <= rows[-1]["period"]:
            continue
        times, eta, along = [], [], []
        for j in range(per):
            sim.run(until=(n + j / per) * PERIOD, progress=False)
            times.append(sim.time)
            eta.append(sim.depth_at(points) - H)
            p = sim.particles()
            x, vy = p["position"][:, 0], p["velocity"][:, 1]
            along.append([vy[x < 0].mean(), vy[(x >= 0) & (x <= 3 * LAM)].mean(),
                          vy[x > 3 * LAM].mean()])
        current = np.mean(along, axis=0)
        z = 2 * np.mean(np.array(eta) * np.exp(2j * math.pi * np.array(times) / PERIOD)[:, None],
                        axis=0).reshape(len(ys), len(xs))
        fit = separate_plane_waves(z, xs, ys, ly)
        d = sim.diagnostics()
        row = dict(period=n, incident=fit["incident"] / args.amplitude, reflection=fit["reflection"],
                   others=fit["others"], residual=fit["residual"],
                   wave_energy=d["wave_energy"], volume=d["volume"],
                   current_maker=current[0], current_domain=current[1],
                   current_absorber=current[2],
                   wall=time.perf_counter() - wall)
        rows.append(row)
        print(f"{n:7d} {row['incident']:8.4f} {100 * row['reflection']:7.3f} "
              f"{100 * row['others']:8.3f} {100 * row['residual']:8.3f} "
              f"{row['wave_energy']:19.4e} {row['volume']:15.6f} {current[0]:12.2e} "
              f"{current[1]:12.2e} {current[2]:12.2e} {row['wall']:7.0f}", flush=True)
        # After every row, so that a run stopped early keeps what it measured.
        text = json.dumps({"command": "python bench/tank_long_run.py",
                           "theta": args.theta, "dx": args.dx, "amplitude": args.amplitude,
                           "drift": scene.layers["x+"].drift,
                           "particles": scene.n_particles, "rows": rows}, indent=1) + "\n"
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        if args.checkpoint:
            sim.save(args.checkpoint)
            saved.write_text(text)


def arrangement(sim, ly, dx):
    """Each particle's distance to its nearest neighbour (periodic in y), in 12 bands across
    the channel (the maker's 4, the domain's 4, the absorbing layer's 4): its mean and spread
    over dx (1 and 0 on the lattice the run starts from), and its smallest."""
    x = sim.particles()["position"]
    nearest = np.empty(len(x))
    for s in range(0, len(x), 500):
        d = x[s:s + 500, None, :] - x[None, :, :]
        d[..., 1] -= ly * np.round(d[..., 1] / ly)
        r = np.hypot(d[..., 0], d[..., 1])
        r[r == 0.0] = np.inf
        nearest[s:s + 500] = r.min(axis=1)
    edges = np.concatenate([np.linspace(-LAM, 0.0, 5), np.linspace(0.0, 3 * LAM, 5)[1:],
                            np.linspace(3 * LAM, 4 * LAM, 5)[1:]])
    band = np.digitize(x[:, 0], edges)
    print(f"t = {sim.time / PERIOD:.0f} periods, {len(x)} particles; nearest neighbour / dx:")
    print(f"{'x [m]':>15} {'particles':>9} {'mean':>7} {'spread':>7} {'least':>7}")
    for b in range(1, len(edges)):
        r = nearest[band == b] / dx
        if len(r):
            print(f"{edges[b - 1]:7.1f}-{edges[b]:6.1f} {len(r):9d} {r.mean():7.4f} {r.std():7.4f} "
                  f"{r.min():7.4f}")


if __name__ == "__main__":
    main()
