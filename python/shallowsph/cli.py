"""Command line interface: ``shallowsph run`` runs the built-in default scene."""

from __future__ import annotations

import argparse
import sys
import time

from . import __version__


def _run(args) -> int:
    from .experiments import paper_pulse_1d, plot_paper_pulse

    start = time.perf_counter()
    result = paper_pulse_1d(dx=args.dx, frames=args.frames)
    seconds = time.perf_counter() - start
    print("shallowsph default scene: the paper's 1D pulse at 3/4 X (Molteni et al. 2013)")
    print(f"  runs: walls / absorbing layers / infinity, {result.particles} particles")
    print(f"  steps {result.steps}, wall time {seconds:.2f} s")
    print(f"  layer reflection: {100 * result.reflection:.3f} % of the incident amplitude")
    print(f"  wave energy left in the domain: {result.energy_left:.2e} of the initial")
    print(f"  water budget error (volume - initial - exchanged): {result.volume_budget_error:.1e}")
    if args.plot:
        try:
            plot_paper_pulse(result, args.plot)
        except ImportError:
            print("  (no figure: install matplotlib, e.g. pip install 'shallowsph[plot]')")
        else:
            print(f"  figure: {args.plot}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="shallowsph",
        description="Shallow-water SPH with absorbing layers (Molteni et al. 2013).",
    )
    parser.add_argument("--version", action="version", version=f"shallowsph {__version__}")
    sub = parser.add_subparsers(dest="command")
    run = sub.add_parser("run", help="run the built-in default scene (the paper's 1D pulse)")
    run.add_argument("--plot", default="shallowsph_default.png", metavar="FILE.png",
                     help="figure to write (default: %(default)s); '' for none")
    run.add_argument("--dx", type=float, default=0.1, help="particle spacing [m]")
    run.add_argument("--frames", type=int, default=5, help="profiles after t = 0, every 7.4 s")
    args = parser.parse_args(argv)
    if args.command != "run":
        parser.print_help()
        return 2
    return _run(args)


if __name__ == "__main__":
    sys.exit(main())
