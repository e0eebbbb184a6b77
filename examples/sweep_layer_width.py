"""The layer's reflection against its width and profile: a parameter sweep on Dask.

Each point runs the 1D pulse of docs/absorbing-layers.md with a layer of that width and
profile and measures R_A against the 'infinity' reference (ss.reflection). The sweep runs on
a dask.distributed cluster: a LocalCluster here, or any scheduler given by its address.

    python examples/sweep_layer_width.py                           # LocalCluster, 2 workers
    python examples/sweep_layer_width.py --scheduler tcp://10.0.0.5:8786
    python examples/sweep_layer_width.py --executor processes      # concurrent.futures
    python examples/sweep_layer_width.py --quick --outdir /tmp     # a coarse smoke run
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

import shallowsph as ss


def layer_reflection(width: float, profile: str, dx: float = 0.1, until: float = 40.0) -> ss.Reflection:
    """R_A of a layer: the scene is built here, on the worker, from plain parameters."""
    length = 60.0
    scene = ss.Scene(lo=(0.0,), hi=(length,), dx=dx, depth=1.0,
                     eta=ss.shape("gaussian", center=[0.75 * length], width=1.5, amplitude=0.01),
                     boundaries={"x-": "wall", "x+": ss.AbsorbingLayer(width, profile=profile)})
    # One thread per run: the cluster runs several at once.
    return ss.reflection(scene, until=until, threads=1)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", help="address of a running dask scheduler")
    parser.add_argument("--executor", choices=("dask", "processes", "serial"), default="dask")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    parser.add_argument("--quick", action="store_true", help="coarse and short (a smoke run)")
    parser.add_argument("--outdir", default=".", help="where to write the .nc and .png")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)

    widths = [0.75, 1.5, 3.0] if args.quick else [0.75, 1.5, 3.0, 4.5, 6.0]
    params = {"width": widths, "profile": ["polynomial", "shifted_hyperbolic"]}
    fixed = dict(dx=0.25, until=8.0) if args.quick else {}

    def fn(width, profile):
        return layer_reflection(width, profile, **fixed)

    if args.executor == "serial":
        ds = ss.sweep(fn, params)
    elif args.executor == "processes":
        import concurrent.futures as cf
        import functools

        with cf.ProcessPoolExecutor(args.workers) as pool:
            ds = ss.sweep(functools.partial(layer_reflection, **fixed), params, pool,
                          name="layer_reflection")
    else:
        from distributed import Client, LocalCluster

        if args.scheduler:
            with Client(args.scheduler) as client:
                ds = ss.sweep(fn, params, client)
        else:
            with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=False,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                ds = ss.sweep(fn, params, client)

    print(ds["amplitude"].to_pandas().map(lambda r: f"{100 * r:.3f} %"))
    best = ds["amplitude"].where(ds["amplitude"] == ds["amplitude"].min(), drop=True)
    print(f"least reflection: {100 * float(np.nanmin(ds['amplitude'])):.3f} % at "
          f"width {best['width'].values[0]} m, {best['profile'].values[0]}")
    ss.io.write_netcdf(ds, out / "sweep_layer_width.nc")

    import matplotlib

    matplotlib.use("Agg")
    ax = ss.plot.reflection(ds, "width", hue="profile")
    ax.set_xlabel("layer width [m]")
    ss.plot.save(ax, out / "sweep_layer_width.png")
    print(f"dataset: {out / 'sweep_layer_width.nc'}, figure: {out / 'sweep_layer_width.png'}")


if __name__ == "__main__":
    main()
