"""A 2D map of the surface with the absorbing layers outlined, at several times.

A radial pulse off-centre in a 16 m basin with layers on every side.

    python examples/surface_2d.py                 # t = 0, 2, 4, 6 s
    python examples/surface_2d.py --until 1 --outdir /tmp
"""

from __future__ import annotations

import argparse
import pathlib

import shallowsph as ss


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--until", type=float, default=6.0, help="end time [s]")
    parser.add_argument("--outdir", default=".", help="where to write the .png")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)

    layer = ss.AbsorbingLayer(width=3.0)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(16.0, 16.0), dx=0.2, depth=1.0,
                     eta=ss.shape("gaussian", center=[6.0, 9.0], width=1.5, amplitude=0.01),
                     boundaries={side: layer for side in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    times = [args.until * k / 3 for k in range(4)]
    fig, axes = plt.subplots(2, 2, figsize=(10, 9), constrained_layout=True)
    for t, ax in zip(times, axes.flat):
        sim.run(until=t)
        ss.plot.surface(sim, ax=ax, vmax=0.002)
    ss.plot.save(fig, out / "surface_2d.png")
    d, d0 = sim.diagnostics(), sim.initial_diagnostics
    print(f"t = {sim.time:g} s, {sim.steps} steps; wave energy left "
          f"{d['wave_energy'] / d0['wave_energy']:.2e}; figure: {out / 'surface_2d.png'}")


if __name__ == "__main__":
    main()
