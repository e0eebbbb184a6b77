"""Long 2D runs with layers on every side: the wave energy a pulse leaves in the box, long
after it has gone, for each layer setting (issue 12: nothing may grow over long runs).

    python bench/layer_long_run.py                               # the default layer
    python bench/layer_long_run.py --tangential 0                # Berenger's split layer
    python bench/layer_long_run.py --box 8 --width 2 --dx 0.25 --pulse 1 --every 40 --until 200
                                                                 # the test's box

A pulse (a = 1 cm, w = 1.5 m unless `--pulse`) off-centre in a square box (default 12 m, dx = 0.2 m, layers
3 m on all sides); the wave energy in the physical domain over the pulse's, every `--every`
seconds. After the pulse has left (some 10 s) it should only decay; a layer that is not
stable on the lattice grows it, slowly at first.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import shallowsph as ss


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--box", type=float, default=12.0, help="side of the square [m]")
    parser.add_argument("--width", type=float, default=3.0, help="layer width [m]")
    parser.add_argument("--dx", type=float, default=0.2, help="particle spacing [m]")
    parser.add_argument("--pulse", type=float, default=1.5, help="pulse width w [m]")
    parser.add_argument("--tangential", type=float, default=None,
                        help="the split layer's tangential share (default: its default)")
    parser.add_argument("--scale", type=float, default=None,
                        help="sigma_max = scale c / width (default: the layer's default)")
    parser.add_argument("--order", type=float, default=None, help="profile order (default: the default)")
    parser.add_argument("--until", type=float, default=600.0, help="run length [s]")
    parser.add_argument("--every", type=float, default=50.0, help="report interval [s]")
    args = parser.parse_args()
    options = {} if args.tangential is None else dict(tangential=args.tangential)
    if args.scale is not None:
        options["sigma_max"] = args.scale * (9.81 * 1.0) ** 0.5 / args.width
    if args.order is not None:
        options["order"] = args.order
    layer = ss.AbsorbingLayer(args.width, **options)
    center = 0.7 * args.box
    scene = ss.Scene(lo=(0.0, 0.0), hi=(args.box, args.box), dx=args.dx, depth=1.0,
                     eta=lambda p: 0.01 * np.exp(-np.sum((p - center) ** 2, axis=1) / args.pulse**2),
                     boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene)
    e0 = sim.diagnostics()["wave_energy"]
    start = time.perf_counter()
    rows = {}
    for t in np.arange(args.every, args.until + 0.5 * args.every, args.every):
        sim.run(until=float(t), progress=False)
        rows[f"{t:g}"] = sim.diagnostics()["wave_energy"] / e0
        print(f"t = {t:6.0f} s  wave energy / pulse's = {rows[f'{t:g}']:.3e}  "
              f"({time.perf_counter() - start:.0f} s)", flush=True)
    print(json.dumps(dict(box=args.box, width=args.width, dx=args.dx,
                          tangential=layer.tangential, energy=rows)))


if __name__ == "__main__":
    main()
