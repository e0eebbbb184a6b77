"""Wave gauges, NetCDF output, a callback and figures, from the Python API.

A Gaussian pulse in a 60 m channel with a wall at x = 0 and an absorbing layer beyond 60 m;
three gauges record the surface every 0.05 s, the run writes a snapshot every 5 s to
``gauges_and_output.nc``, and the figure shows the profiles and the gauge series.

    python examples/gauges_and_output.py                  # until t = 40 s
    python examples/gauges_and_output.py --until 5 --outdir /tmp
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

import shallowsph as ss


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--until", type=float, default=40.0, help="end time [s]")
    parser.add_argument("--outdir", default=".", help="where to write the .nc and .png")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)

    # Shapes instead of lambdas: the scene can be written to TOML and stored in the file.
    scene = ss.Scene(lo=(0.0,), hi=(60.0,), dx=0.1, depth=1.0,
                     eta=ss.shape("gaussian", center=[45.0], width=1.5, amplitude=0.01),
                     boundaries={"x-": "wall", "x+": ss.AbsorbingLayer(width=3.0)})
    sim = ss.Simulation(scene)
    gauges = ss.Gauges([[15.0], [30.0], [55.0]], every=0.05,
                       names=["near_wall", "middle", "near_layer"])
    energy = []  # in-process recording through the callback
    sim.run(until=args.until, every=5.0, output=out / "gauges_and_output.nc", gauges=gauges,
            callback=lambda s: energy.append((s.time, s.diagnostics()["wave_energy"])))

    print(f"t = {sim.time} s after {sim.steps} steps")
    for k, name in enumerate(gauges.names):
        print(f"  gauge {name:>10}: max eta {np.max(gauges.eta[:, k]):.2e} m, "
              f"max |u| {np.max(np.abs(gauges.u[:, k, 0])):.2e} m/s")
    e0 = energy[0][1]
    print("  wave energy in the domain: " + ", ".join(f"{e / e0:.3f} (t = {t:g})" for t, e in energy))

    import xarray as xr

    with xr.open_dataset(out / "gauges_and_output.nc") as ds:
        print(f"  {out / 'gauges_and_output.nc'}: {dict(ds.sizes)}, eta in {ds['eta'].attrs['units']}")
        # The scene is stored in the file and can be rebuilt from it.
        again = ss.io.scene_file(ds).scene
        assert again.n_particles == scene.n_particles

        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), constrained_layout=True,
                                          gridspec_kw={"height_ratios": [1.6, 1]})
        ss.plot.profiles(ds, ax=top)
        ss.plot.gauge_series(gauges, ax=bottom)
        ss.plot.save(fig, out / "gauges_and_output.png")
    print(f"  figure: {out / 'gauges_and_output.png'}")


if __name__ == "__main__":
    main()
