"""Command line interface.

``shallowsph run`` runs the built-in default scene (the paper's 1D experiment: a pulse at
3/4 X between walls, with absorbing layers and on an 'infinite' domain), prints a summary and
writes a NetCDF file and a figure. ``shallowsph run SCENE.toml`` runs a scene file;
``shallowsph check SCENE.toml`` only validates one.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

from ._core import __version__
from .errors import SceneFileError, SimulationDiverged

DEFAULT_UNTIL = 37.0  # five of the paper's 7.4 s frames
DEFAULT_EVERY = 7.4


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def _note(message: str) -> None:
    print(f"  ({message})")


def _optional_output(path, write, what: str, hint: str) -> None:
    """Writes an output file if a path was given; says where, or why not."""
    if not path:
        return
    try:
        write(path)
    except ImportError as exc:
        _note(f"no {what}: {exc}; {hint}")
    else:
        print(f"  {what}: {path}")


def _save_figure(fig, path) -> None:
    from .plot import save

    save(fig, path)


def _matplotlib():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# -- the default scene --------------------------------------------------------------------
def _run_default(args) -> int:
    from .experiments import paper_pulse_1d

    until = DEFAULT_UNTIL if args.until is None else args.until
    every = DEFAULT_EVERY if args.every is None else args.every
    if args.frames is not None and args.until is None:
        until = args.frames * every
    frames = max(1, math.ceil(until / every - 1e-9))
    interval = until / frames
    start = time.perf_counter()
    result = paper_pulse_1d(dx=args.dx, frame_interval=interval, frames=frames,
                            **({"threads": args.threads} if args.threads else {}))
    seconds = time.perf_counter() - start
    print("shallowsph default scene: the paper's 1D pulse at 3/4 X (Molteni et al. 2013)")
    print(f"  runs: walls / absorbing layers / infinity, {result.particles} particles")
    print(f"  until t = {until:g} s, profiles every {interval:g} s")
    print(f"  steps {result.steps}, wall time {seconds:.2f} s")
    print(f"  layer reflection: {100 * result.reflection:.3f} % of the incident amplitude")
    print(f"  wave energy left in the domain: {result.energy_left:.2e} of the initial")
    print(f"  water budget error (volume - initial - exchanged): {result.volume_budget_error:.1e}")
    out = "shallowsph_default.nc" if args.out is None else args.out
    plot = "shallowsph_default.png" if args.plot is None else args.plot

    def write_nc(path):
        from .io import paper_pulse_dataset, write_netcdf

        write_netcdf(paper_pulse_dataset(result), path)

    def write_png(path):
        _matplotlib()
        from .plot import paper_pulse

        _save_figure(paper_pulse(result), path)

    _optional_output(out, write_nc, "output", "install it with pip install 'shallowsph[io]'")
    _optional_output(plot, write_png, "figure", "install it with pip install 'shallowsph[plot]'")
    return 0


# -- scene files --------------------------------------------------------------------------
def _budget(sim) -> float:
    d, d0 = sim.diagnostics(), sim.initial_diagnostics
    return abs(d["volume"] - (d0["volume"] + d["volume_exchanged"])) / d0["volume"]


def _scene_figure(ds, gauges):
    plt = _matplotlib()
    from .plot import gauge_series, profiles, surface

    rows = 2 if gauges is not None and len(gauges.t) else 1
    dim = int(ds.attrs["dim"])
    size = (8, 4.2 * rows) if dim == 1 else (6.8, 5.4 + 3.2 * (rows - 1))
    ratios = [1.6, 1] if rows == 2 else [1]
    fig, axes = plt.subplots(rows, 1, figsize=size, constrained_layout=True, squeeze=False,
                             gridspec_kw={"height_ratios": ratios})
    if dim == 1:
        profiles(ds, ax=axes[0, 0])
        axes[0, 0].set_title("surface profiles (shaded: absorbing layers)")
    else:
        surface(ds, ax=axes[0, 0])
    if rows == 2:
        gauge_series(gauges, ax=axes[1, 0])
        axes[1, 0].set_title("gauges")
    return fig


def _load(path):
    from .scenefile import load

    return load(pathlib.Path(path))


def _run_scene(args) -> int:
    from .io import Recorder, write_netcdf

    sf = _load(args.scene)
    until = args.until if args.until is not None else sf.run.get("until")
    if until is None:
        raise _UsageError(f"{args.scene}: give the end time, with --until T or [run] until = T")
    every = args.every if args.every is not None else sf.run.get("every")
    stem = pathlib.Path(args.scene).stem
    out = args.out if args.out is not None else sf.run.get("output", f"{stem}.nc")
    plot = args.plot if args.plot is not None else sf.run.get("plot", f"{stem}.png")
    progress = args.progress if args.progress is not None else sf.run.get("progress")
    sim = sf.make_simulation(**({"threads": args.threads} if args.threads else {}))
    scene = sim.scene
    gauges = sf.make_gauges()
    layers = ", ".join(f"{s}: {l.width:g} m {l.profile}" for s, l in scene.layers.items()) or "none"
    print(f"shallowsph: {args.scene}")
    print(f"  scene: {scene.dim}D, {len(sim)} particles, layers: {layers}")
    recorder = Recorder(sim, [] if gauges is None else [gauges])
    start = time.perf_counter()
    sim.run(until, every=every, callback=recorder.snapshot, gauges=gauges, progress=progress)
    seconds = time.perf_counter() - start
    d, d0 = sim.diagnostics(), sim.initial_diagnostics
    print(f"  until t = {until:g} s" + (f", snapshots every {every:g} s" if every else ""))
    print(f"  steps {sim.steps}, wall time {seconds:.2f} s")
    if d0["wave_energy"] > 0:
        print(f"  wave energy left in the domain: {d['wave_energy'] / d0['wave_energy']:.2e} "
              "of the initial")
    print(f"  water budget error (volume - initial - exchanged): {_budget(sim):.1e}")
    if gauges is not None and len(gauges.t):
        import numpy as np

        peaks = ", ".join(f"{n} {np.nanmax(np.abs(gauges.eta[:, k])):.3g} m"
                          for k, n in enumerate(gauges.names))
        print(f"  gauges, max |eta|: {peaks}")
    if args.reflection:
        if not scene.layers:
            _note("no reflection: the scene has no absorbing layer")
        else:
            from .reflection import reflection

            r = reflection(scene, until=until, **sf.simulation)
            print(f"  layer reflection: R_A = {100 * r.amplitude:.3f} % of the incident "
                  f"amplitude, R_E = {r.energy:.1e}")
    ds = None

    def dataset():
        nonlocal ds
        if ds is None:
            ds = recorder.to_dataset()
        return ds

    _optional_output(out, lambda p: write_netcdf(dataset(), p), "output",
                     "install it with pip install 'shallowsph[io]'")
    _optional_output(plot, lambda p: _save_figure(_scene_figure(dataset(), gauges), p), "figure",
                     "install it with pip install 'shallowsph[plot]'")
    return 0


def _check(args) -> int:
    sf = _load(args.scene)
    scene = sf.scene
    sides = ", ".join(f"{s}: {k if isinstance(k, str) else 'layer'}"
                      for s, k in scene.boundaries.items())
    print(f"{args.scene}: ok, a {scene.dim}D scene of {scene.n_particles} particles ({sides})")
    return 0


class _UsageError(Exception):
    pass


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="shallowsph",
        description="Shallow-water SPH with absorbing layers (Molteni et al. 2013).",
        epilog="Run 'shallowsph run' for the paper's experiment, or 'shallowsph run "
               "SCENE.toml' for a scene file (see docs/user-guide.md).",
    )
    parser.add_argument("--version", action="version", version=f"shallowsph {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    run = sub.add_parser(
        "run", help="run a scene file, or the built-in default scene (the paper's 1D pulse)",
        description="Runs SCENE.toml, or without it the built-in default scene: the paper's 1D "
                    "pulse at 3/4 X between walls, with absorbing layers and on an 'infinite' "
                    "domain. Prints a summary and writes a NetCDF file and a PNG figure.",
    )
    run.add_argument("scene", nargs="?", metavar="SCENE.toml", help="scene file (default: the "
                     "built-in scene)")
    run.add_argument("--until", type=_positive, metavar="T",
                     help=f"end time [s] (default: the file's [run] until; built-in: "
                          f"{DEFAULT_UNTIL:g})")
    run.add_argument("--every", type=_positive, metavar="DT",
                     help=f"snapshot interval [s] (default: the file's [run] every; built-in: "
                          f"profiles every {DEFAULT_EVERY:g})")
    run.add_argument("--out", metavar="FILE", help="NetCDF file to write (default: the file's "
                     "[run] output, else SCENE.nc; built-in: shallowsph_default.nc); '' for none")
    run.add_argument("--plot", metavar="FILE.png", help="figure to write (default: the file's "
                     "[run] plot, else SCENE.png; built-in: shallowsph_default.png); '' for none")
    run.add_argument("--reflection", action="store_true",
                     help="also measure the layers' reflection against the 'infinity' run "
                          "(runs the scene twice more)")
    bar = run.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None,
                     help="always show a progress bar (default: in a terminal only)")
    bar.add_argument("--no-progress", dest="progress", action="store_false",
                     help="never show a progress bar")
    run.add_argument("--threads", type=int, metavar="N", help="worker threads (default: all)")
    run.add_argument("--dx", type=_positive, default=0.1,
                     help="built-in scene: particle spacing [m] (default: %(default)s)")
    run.add_argument("--frames", type=int, default=None, help=argparse.SUPPRESS)
    check = sub.add_parser("check", help="validate a scene file without running it")
    check.add_argument("scene", metavar="SCENE.toml")
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "check":
            return _check(args)
        if args.scene is None:
            return _run_default(args)
        return _run_scene(args)
    except (SceneFileError, FileNotFoundError, _UsageError) as exc:
        print(f"shallowsph: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"shallowsph: the simulation diverged: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("shallowsph: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
