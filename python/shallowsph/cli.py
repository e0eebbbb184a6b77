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

from . import documentation
from ._core import __version__
from .errors import CheckpointError, LayerEmptied, OutputError, SceneFileError, SimulationDiverged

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


def _check_output(path, given: str = "--out", scene=None) -> None:
    """A usage error (exit 2) before running if the folder of an output file is missing or
    not writable; ``given`` says where the path came from (a flag, or a key of ``scene``)."""
    if not path:
        return
    from ._datasets import check_output as check

    try:
        check(path, given)
    except OutputError as exc:
        raise _UsageError(f"{scene}: {exc}" if scene else str(exc)) from None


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
    out = "shallowsph_default.nc" if args.out is None else args.out
    _check_output(out)  # before the three runs, not after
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


def _scene_figure(ds):
    """The figure of a scene's run file: profiles (1D) or the surface (2D), and the gauges."""
    plt = _matplotlib()
    from .plot import gauge_series, profiles, surface

    if "run" in ds.dims:  # the default scene's file
        from .plot import paper_pulse

        return paper_pulse(ds)
    if "time" not in ds.dims or ds.sizes["time"] == 0:
        raise _UsageError("the run file holds no snapshot to draw")
    rows = 2 if "gauge_time" in ds.dims and ds.sizes["gauge_time"] else 1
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
        gauge_series(ds, ax=axes[1, 0])
        axes[1, 0].set_title("gauges")
    return fig


def _load(path, overrides=()):
    from .scenefile import load

    return load(pathlib.Path(path), overrides=_overrides(overrides))


def _overrides(pairs) -> dict:
    """``--set KEY=VALUE`` pairs as {"scene.dx": 0.05, ...}: each VALUE read as a TOML value
    (``0.05``, ``[1.0, 2.0]``, ``"wall"``, ``{ width = 3.0 }``), a bare word as a string."""
    from ._toml import parse_value

    out = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise _UsageError(f"--set needs KEY=VALUE (e.g. scene.dx=0.05), got {pair!r}")
        out[key] = parse_value(text.strip())
    return out


def _prepare(args):
    """The scene file of ``args`` with every check ``run`` makes before its first step: the
    scene, its initial state, the options (the simulation is built, or resumed from
    ``--restart``) and the gauges."""
    sf = _load(args.scene, getattr(args, "set", None) or ())
    threads = {"threads": args.threads} if getattr(args, "threads", None) else {}
    sim = sf.make_simulation(**threads)
    restart = getattr(args, "restart", None)
    if restart:
        from .simulation import Simulation

        sim = Simulation.load(restart, scene=sf.scene, **threads)
    return sf, sim, sf.make_gauges(sim)


def _run_scene(args) -> int:
    from .io import Recorder

    sf, sim, gauges = _prepare(args)
    until = args.until if args.until is not None else sf.run.get("until")
    if until is None:
        raise _UsageError(f"{args.scene}: give the end time, with --until T or [run] until = T")
    if until < sim.time:
        raise _UsageError(f"{args.restart} is at t = {sim.time:g} s, after the end time "
                          f"{until:g} s; give a later --until")
    every = args.every if args.every is not None else sf.run.get("every")
    stem = pathlib.Path(args.scene).stem
    out = args.out if args.out is not None else sf.run.get("output", f"{stem}.nc")
    plot = args.plot if args.plot is not None else sf.run.get("plot", f"{stem}.png")
    progress = args.progress if args.progress is not None else sf.run.get("progress")
    if args.out is not None:
        _check_output(out)
    else:
        _check_output(out, "run.output", args.scene)
    if out:
        try:
            from ._datasets import require_netcdf4

            require_netcdf4()
        except ImportError as exc:
            _note(f"no output: {exc}")
            out = None
    scene = sim.scene
    layers = ", ".join(f"{s}: {l.width:g} m {l.profile}" for s, l in scene.layers.items()) or "none"
    print(f"shallowsph: {args.scene}")
    print(f"  scene: {scene.dim}D, {len(sim)} particles, layers: {layers}")
    # The run writes `out` as it goes (and keeps it if it diverges or is interrupted); a
    # figure without a file is drawn from snapshots kept in memory.
    recorder = Recorder(sim, [] if gauges is None else [gauges]) if plot and not out else None
    if args.restart:
        print(f"  resumed from {args.restart} at t = {sim.time:g} s, step {sim.steps}")
    checkpoint = {}
    if args.checkpoint:
        checkpoint = dict(checkpoint=args.checkpoint, checkpoint_seconds=args.checkpoint_seconds)
    start = time.perf_counter()
    try:
        sim.run(until, every=every, output=out or None, gauges=gauges, progress=progress,
                callback=None if recorder is None else recorder.snapshot, **checkpoint)
    except (ValueError, TypeError) as exc:  # refused before the first step (an end time
        # the time step cannot reach, ...): the file's [run] table or the flags
        raise SceneFileError(f"{args.scene}: `run`: {exc}") from None
    except (SimulationDiverged, LayerEmptied, KeyboardInterrupt) as exc:
        if out and pathlib.Path(out).is_file():
            print(f"  output (up to t = {sim.time:g} s): {out}")
        if args.checkpoint and isinstance(exc, KeyboardInterrupt):
            sim.save(args.checkpoint)  # a consistent state between steps
            print(f"  checkpoint at t = {sim.time:g} s: {args.checkpoint} (continue with "
                  f"--restart {args.checkpoint})")
        raise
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
    if out:
        print(f"  output: {out}")
    if args.checkpoint:
        print(f"  checkpoint: {args.checkpoint}")

    def figure(path):
        if recorder is not None:
            _save_figure(_scene_figure(recorder.to_dataset()), path)
            return
        from ._datasets import require_xarray

        with require_xarray().open_dataset(out) as ds:
            _save_figure(_scene_figure(ds), path)

    _optional_output(plot, figure, "figure", "install it with pip install 'shallowsph[plot]'")
    return 0


def _plot(args) -> int:
    from ._datasets import require_xarray

    path = pathlib.Path(args.file)
    if not path.is_file():
        raise _UsageError(f"no run file {str(path)!r}")
    figure = args.out if args.out is not None else str(path.with_suffix(".png"))
    _check_output(figure, "--out" if args.out is not None else "the figure")
    xr = require_xarray()
    try:
        ds = xr.open_dataset(path)
    except (OSError, ValueError) as exc:
        raise _UsageError(f"{path} is not a NetCDF run file: {exc}") from None
    with ds:
        if "status" in ds.attrs and ds.attrs["status"] != "complete":
            _note(f"the run stopped early: {ds.attrs['status']}")
        _save_figure(_scene_figure(ds), figure)
    print(f"  figure: {figure}")
    return 0


def _check(args) -> int:
    from .run import check_progress

    sf, sim, gauges = _prepare(args)
    if sf.run.get("until") is not None:
        try:
            check_progress(sim, sf.run["until"])
        except ValueError as exc:
            raise SceneFileError(f"{args.scene}: `run.until`: {exc}") from None
    _check_output(sf.run.get("output"), "run.output", args.scene)
    scene = sf.scene
    sides = ", ".join(f"{s}: {k if isinstance(k, str) else 'layer'}"
                      for s, k in scene.boundaries.items())
    extra = f", {len(gauges)} gauges" if gauges is not None else ""
    print(f"{args.scene}: ok, a {scene.dim}D scene of {len(sim)} particles ({sides}){extra}")
    return 0


class _UsageError(Exception):
    pass


def _docs(args) -> int:
    pages = documentation()
    if args.name is None:
        width = max(len(name) for name in pages)
        for name, path in pages.items():
            print(f"{name:<{width}}  {path}")
        return 0
    name = args.name.removeprefix("docs/").removesuffix(".md")
    if name not in pages:
        raise _UsageError(f"no page {args.name!r} in the documentation; the pages are "
                          + ", ".join(pages))
    print(pages[name])
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="shallowsph",
        description="Shallow-water SPH with absorbing layers (Molteni et al. 2013).",
        epilog="Run 'shallowsph run' for the paper's experiment, or 'shallowsph run "
               "SCENE.toml' for a scene file; 'python -m pydoc shallowsph.scenefile' "
               "describes the file's tables and keys.",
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
    check = sub.add_parser(
        "check", help="validate a scene file without running it",
        description="Makes every check 'run' makes before its first step (the scene, its "
                    "initial state, the [simulation] options, the gauges) without stepping.",
    )
    check.add_argument("scene", metavar="SCENE.toml")
    run.add_argument("--checkpoint", metavar="FILE.ckpt",
                     help="save the run there every --checkpoint-seconds of wall time, at the "
                          "end and on Ctrl-C (resume with --restart)")
    run.add_argument("--checkpoint-seconds", type=_positive, default=600.0, metavar="S",
                     help="wall seconds between checkpoints (default: %(default)g)")
    run.add_argument("--restart", metavar="FILE.ckpt",
                     help="resume the run saved there (by --checkpoint, of this scene file) "
                          "and continue to the end time")
    plot = sub.add_parser("plot", help="draw a run file",
                          description="Draws the figure 'run' writes from a run file "
                                      "(profiles or surface, and the gauges).")
    plot.add_argument("file", metavar="RUN.nc")
    plot.add_argument("--out", metavar="FILE.png",
                      help="figure to write (default: RUN.png next to the file)")
    docs = sub.add_parser(
        "docs", help="list the documentation installed with the package, or print one page's path",
        description="The Markdown pages (and their figures) the docstrings cite as docs/NAME.md "
                    "are installed with the package; without NAME this lists them.",
    )
    docs.add_argument("name", nargs="?", metavar="NAME", help="a page, e.g. coast or coast.md")
    for command in (run, check):
        command.add_argument(
            "--set", action="append", metavar="KEY=VALUE", default=[],
            help="override a key of the scene file, e.g. --set scene.dx=0.05 or --set "
                 "simulation.kernel=cubic_spline or --set 'scene.boundaries.x+={ width = 3.0 }' "
                 "(the value is TOML; a bare word is a string); repeatable")
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "check":
            return _check(args)
        if args.command == "plot":
            return _plot(args)
        if args.command == "docs":
            return _docs(args)
        if args.scene is None:
            for flag, value in (("--set", args.set), ("--checkpoint", args.checkpoint),
                                ("--restart", args.restart)):
                if value:
                    raise _UsageError(f"{flag} needs a scene file: give SCENE.toml")
            return _run_default(args)
        return _run_scene(args)
    except (SceneFileError, CheckpointError, FileNotFoundError, _UsageError) as exc:
        print(f"shallowsph: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"shallowsph: the simulation diverged: {exc}", file=sys.stderr)
        return 1
    except LayerEmptied as exc:
        print(f"shallowsph: the run stopped: {exc}", file=sys.stderr)
        return 1
    except OutputError as exc:
        print(f"shallowsph: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("shallowsph: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
