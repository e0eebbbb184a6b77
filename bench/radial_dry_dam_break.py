"""A cylindrical dam break onto a dry bed (2D): a column of water 1 m deep and 1 m in radius at
rest, dry ground around it, t = 0.3 s, against a fine axisymmetric finite-volume solution
(`shallowsph._radial`, dr = 2.5 mm, the dry bed taken as 1e-7 m of water).

For each dx: the depth profile's mean |error| along three rays (0, 22.5 and 45 degrees) over
the reference's wet region (h > 1e-4 m), in % of h0; the leading particle's radius against
the reference's front (h > 1e-4 m); and the fastest particle's speed over 2 sqrt(g h0), which
no water exceeds (the reference's fastest, where h > 1e-4 m, is 0.914). docs/coast.md,
"Refining the front", has the table.

    python bench/radial_dry_dam_break.py                      # dx 0.05 and 0.025, unsplit
    python bench/radial_dry_dam_break.py --split 1.5 --dx 0.05 0.025 0.0125   # 2 min at 0.0125
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import shallowsph as ss
from shallowsph._radial import radial_shallow_water

G = 9.81
UNTIL = 0.3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[0.05, 0.025])
    parser.add_argument("--split", type=float, default=None, help="split_spacing (default: off)")
    args = parser.parse_args()
    r_ref, h_ref, u_ref = radial_shallow_water(lambda r: np.where(r < 1.0, 1.0, 1e-7),
                                               until=UNTIL, r_max=3.5)
    wet_ref = h_ref > 1e-4
    front_ref = r_ref[wet_ref].max()
    c0 = math.sqrt(G)
    print(f"reference: front {front_ref:.3f} m, fastest {u_ref[wet_ref].max() / (2 * c0):.3f} "
          "of 2 c0")
    options = {} if args.split is None else {"split_spacing": args.split}
    rs = np.linspace(0.0, 2.9, 300)
    exact = np.interp(rs, r_ref, h_ref)
    wet = exact > 1e-4
    print("dx [m], particles at the end, profile error per ray [% of h0], front [m], "
          "fastest / 2 c0")
    for dx in args.dx:
        scene = ss.Scene(lo=(-3.0, -3.0), hi=(3.0, 3.0), dx=dx, bed=0.0, level=1.0,
                         eta=lambda p: np.where(np.hypot(p[:, 0], p[:, 1]) < 1.0, 0.0, -1.0))
        sim = ss.Simulation(scene, **options)
        sim.run(until=UNTIL, progress=False)
        errors = []
        for angle in (0.0, math.pi / 8, math.pi / 4):
            points = np.c_[rs * math.cos(angle), rs * math.sin(angle)]
            depth = np.nan_to_num(sim.depth_at(points))
            errors.append(100 * np.mean(np.abs(depth[wet] - exact[wet])))
        p = sim.particles()
        front = np.hypot(p["position"][:, 0], p["position"][:, 1]).max()
        fastest = np.linalg.norm(p["velocity"], axis=1).max() / (2 * c0)
        print(f"{dx:7.4f} {len(sim):7d}  " + " ".join(f"{e:.3f}" for e in errors)
              + f"  {front:.3f}  {fastest:.3f}", flush=True)


if __name__ == "__main__":
    main()
