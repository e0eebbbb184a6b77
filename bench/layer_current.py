"""A lasting current through absorbing layers: issue 11's bore (1.0 | 0.5 m dam break, 2 m
layers on both ends) run long after its waves have left: with the default (the layers'
particles split and merge, ``layer_split_spacing=1.5``), without (``off``:
``layer_split_spacing=None``), and with splitting everywhere (``split``: ``split_spacing``).

Behind the bore the water flows at u* = 0.92 m/s for good: the left layer must feed it and
the right layer must take it in. Each case prints, at each time, the particle count (and how
many are in the right layer, which a current piles up without merging), the largest and the
mean error of the domain's velocity against Stoker's u* and of its depth against h*, and
the wall time. The attribution cases:

- ``left``: the right layer 30 m further away, so that for 24 s only the left layer's
  particles reach the first 10 m (what the splits alone do);
- ``wide``: no splitting (``off``), the left layer 10 m wide, so that it takes 13.8 s to empty (what
  the layer alone does while it still has particles).

    python bench/layer_current.py                 # every case, about 2 minutes here
    python bench/layer_current.py --cases 1d --json docs/data/layer_current.json
    python bench/layer_current.py --cases widths   # the noise against the layers' width

Results: BENCHMARKS.md and docs/absorbing-layers.md ("Mean currents through layers").
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import shallowsph as ss

H_STAR, U_STAR = ss.analysis.stoker_star_state(1.0, 0.5)


def scene(dim: int, hi: float = 10.0, left_width: float = 2.0, dx: float | None = None,
          width: float = 2.0) -> ss.Scene:
    """The bore's scene: 1D at dx = 0.02, 2D (a 1 m channel periodic in y) at dx = 0.1 unless
    ``dx`` is given; the right layer ``width`` wide, the left one ``left_width`` (or ``width``
    when that is given)."""
    depth = lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5)  # noqa: E731
    left_width = width if width != 2.0 else left_width
    boundaries = {"x-": ss.AbsorbingLayer(width=left_width),
                  "x+": ss.AbsorbingLayer(width=width)}
    if dim == 1:
        return ss.Scene(lo=(-10.0,), hi=(hi,), dx=dx or 0.02, depth=depth,
                        boundaries=boundaries)
    boundaries.update({"y-": "periodic", "y+": "periodic"})
    return ss.Scene(lo=(-10.0, 0.0), hi=(hi, 1.0), dx=dx or 0.1, depth=depth,
                    boundaries=boundaries)


def run(name: str, sc: ss.Scene, times, window=None, **options) -> dict:
    sim = ss.Simulation(sc, **options)
    rows, start = [], time.perf_counter()
    for t in times:
        try:
            sim.run(until=float(t))
        except ss.ShallowSphError as exc:  # LayerEmptied, or a kernel outgrowing a channel
            rows.append({"t": float(t), "stopped": round(sim.time, 2), "error": type(exc).__name__})
            print(f"{name:>10}  t={t:6.1f}  stopped with {type(exc).__name__} at {sim.time:.2f} s")
            break
        p = sim.particles()
        x = p["position"][:, 0]
        inside = ~p["in_layer"]
        if window is not None:
            inside &= (x > window[0]) & (x < window[1])
        du = np.abs(p["velocity"][inside, 0] / U_STAR - 1)
        dh = np.abs(p["depth"][inside] / H_STAR - 1)
        row = {"t": float(t), "count": len(sim), "right_layer": int(np.sum(x > sc.hi[0])),
               "u_max_pct": 100 * float(du.max()), "u_mean_pct": 100 * float(du.mean()),
               "h_max_pct": 100 * float(dh.max()), "ids_made": int(p["id"].max()) + 1,
               "wall_s": round(time.perf_counter() - start, 1)}
        rows.append(row)
        print(f"{name:>10}  t={t:6.1f}  N={row['count']:5d} (right layer {row['right_layer']:4d})"
              f"  u* max {row['u_max_pct']:5.2f} % mean {row['u_mean_pct']:5.2f} %"
              f"  h* max {row['h_max_pct']:5.2f} %  wall {row['wall_s']:6.1f} s", flush=True)
    return {"case": name, "rows": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", nargs="+", default=["1d", "2d", "left", "wide"])
    parser.add_argument("--json", help="write the rows here")
    args = parser.parse_args()
    out = []
    long_1d = [8, 16, 24, 40, 80, 120]
    if "1d" in args.cases:
        out.append(run("1d off", scene(1), long_1d, layer_split_spacing=None))
        out.append(run("1d", scene(1), long_1d))
        out.append(run("1d split", scene(1), long_1d, split_spacing=1.5))
    if "2d" in args.cases:
        out.append(run("2d off", scene(2), [8, 16, 24, 40], layer_split_spacing=None))
        out.append(run("2d", scene(2), [8, 16, 24, 40]))
        out.append(run("2d split", scene(2), [8, 16, 24, 40], split_spacing=1.5))
    if "widths" in args.cases:
        # The layers' noise against their width and the particle spacing, 1D and 2D.
        for dim, dx, width in ((1, 0.1, 2.0), (1, 0.1, 4.0), (1, 0.1, 8.0), (1, 0.05, 2.0),
                               (1, 0.05, 4.0), (1, 0.025, 2.0), (2, 0.1, 4.0)):
            times = long_1d if dim == 1 else [8, 16, 24, 40, 80]
            out.append(run(f"{dim}d {dx} {width:g}m", scene(dim, dx=dx, width=width), times))
    if "left" in args.cases:
        out.append(run("left split", scene(1, hi=40.0), [8, 12, 16, 20, 24], window=(-10, 0),
                       split_spacing=1.5))
    if "wide" in args.cases:
        out.append(run("wide", scene(1, hi=40.0, left_width=10.0), [8, 12, 16, 20, 24],
                       window=(-10, 0), layer_split_spacing=None))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"u_star": U_STAR, "h_star": H_STAR, "cases": out}, f, indent=1)


if __name__ == "__main__":
    main()
