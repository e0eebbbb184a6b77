"""A converged finite-volume runup for the solitary wave on a plane beach (NTHMP benchmark 1).

    python bench/runup_reference.py                    # dx = 0.05 ... 0.003125 (~12 min)
    python bench/runup_reference.py --finest 0.00625   # stop at 0.00625 (~3 min)

The set-up is the SPH test's (tests/test_coast.py,
test_a_solitary_wave_runs_up_a_plane_beach_as_synolakis_law): d = 1 m, a 1:19.85 beach
z = -d + max(0, x / cot) with its toe at x = 0, a solitary wave of height H = ratio d
centred at acosh(sqrt(20)) / gamma offshore of the toe, u = c eta / (d + eta), walls at
x = centre - 25 and x = cot (d + 0.25), g = 9.81, to t = 22 s. It is solved with the
well-balanced second-order solver in tests/fv1d.py (hydrostatic reconstruction, HLL, MC
limiter, SSP-RK2, CFL 0.45).

The runup is the highest bed elevation the water reaches: the maximum over all steps of
z at the last wet cell, wet meaning h > threshold, for thresholds 1e-3, 1e-4 and 1e-5 m
(the primary one is 1e-5 m). Also reported per threshold: the maximum of the surface
h + z at that cell (the shoreline elevation if the surface is flat there) and the bed at
the shoreline placed between the last wet cell and the next by linear interpolation of h
to the threshold (a sub-cell value; the last-wet-cell value moves in steps of dx / cot).
Where three successive halvings of dx converge monotonically, the runup is Richardson
extrapolated from the last three with their observed order. The reference is the law
R / d = 2.831 sqrt(cot) ratio^(5/4) (Synolakis 1987).

Writes docs/data/runup_reference.json and prints a table.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import fv1d  # noqa: E402

G, D, COT, T_END = 9.81, 1.0, 19.85, 22.0
THRESHOLDS = (1e-3, 1e-4, 1e-5)
PRIMARY = 1e-5
DEFINITIONS = ("z_last_wet", "eta_last_wet", "z_interpolated")


def setup(ratio):
    height = ratio * D
    gamma = math.sqrt(3 * height / (4 * D**3))
    centre = -math.acosh(math.sqrt(20.0)) / gamma
    c = math.sqrt(G * (D + height))
    eta = lambda x: height / np.cosh(gamma * (x - centre)) ** 2
    bed = lambda x: -D + np.maximum(0.0, x / COT)
    return dict(lo=centre - 25.0, hi=COT * (D + 0.25), bed=bed,
                h0=lambda x: eta(x) - bed(x), u0=lambda x: c * eta(x) / (D + eta(x)))


def law(ratio):
    return 2.831 * math.sqrt(COT) * ratio**1.25 * D


def shoreline(sol, threshold):
    """(x, z, eta, z_interpolated) at the last cell with h > threshold."""
    wet = sol.h > threshold
    i = sol.h.size - 1 - int(np.argmax(wet[::-1]))
    z, eta = float(sol.z[i]), float(sol.h[i] + sol.z[i])
    if i + 1 < sol.h.size:
        h1, h2 = sol.h[i], sol.h[i + 1]
        frac = (h1 - threshold) / (h1 - h2)
        z_interp = float(sol.z[i] + frac * (sol.z[i + 1] - sol.z[i]))
    else:
        z_interp = z
    return float(sol.x[i]), z, eta, z_interp


def run(ratio, cells, keep_series):
    s = setup(ratio)
    best = {thr: dict(z_last_wet=-D, eta_last_wet=-D, z_interpolated=-D, t_of_max=0.0)
            for thr in THRESHOLDS}
    series = []

    def callback(t, sol):
        for thr in THRESHOLDS:
            x, z, eta, zi = shoreline(sol, thr)
            b = best[thr]
            if z > b["z_last_wet"]:
                b["z_last_wet"], b["t_of_max"] = z, t
            b["eta_last_wet"] = max(b["eta_last_wet"], eta)
            b["z_interpolated"] = max(b["z_interpolated"], zi)
            if keep_series and thr == PRIMARY:
                series.append((t, x, z, eta))

    start = time.perf_counter()
    sol = fv1d.solve((s["lo"], s["hi"], cells), s["bed"], s["h0"], s["u0"], T_END,
                     gravity=G, callback=callback)
    seconds = time.perf_counter() - start
    assert sol.clipped == 0.0, sol.clipped
    level = dict(dx=sol.dx, cells=cells, steps=sol.steps, seconds=round(seconds, 1),
                 runup={f"{thr:g}": best[thr] for thr in THRESHOLDS})
    return level, series


def richardson(values):
    """Extrapolate the last three of a sequence at dx halving, or None if not regular."""
    if len(values) < 3:
        return None
    a, b, c = values[-3:]
    d1, d2 = b - a, c - b
    if d1 == 0.0 or d2 == 0.0 or d1 * d2 < 0.0:
        return None
    order = math.log2(d1 / d2)
    if not 0.5 <= order <= 3.0:  # beyond the scheme's order: noise, not convergence
        return None
    return dict(value=c + d2 / (2.0**order - 1.0), order=order)


def subsample(series, points=500):
    arr = np.asarray(series)
    pick = np.unique(np.linspace(0, len(arr) - 1, points).round().astype(int))
    t, x, z, eta = arr[pick].T
    return dict(threshold=PRIMARY, t=t.round(5).tolist(), x=x.round(6).tolist(),
                z=z.round(7).tolist(), eta=eta.round(7).tolist())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--coarsest", type=float, default=0.05)
    parser.add_argument("--finest", type=float, default=0.003125)
    parser.add_argument("--ratios", type=float, nargs="+", default=[0.019, 0.01])
    parser.add_argument("--json", type=Path, default=ROOT / "docs/data/runup_reference.json")
    args = parser.parse_args()
    out = dict(setup=dict(d=D, cot=COT, t_end=T_END, gravity=G, cfl=0.45, limiter="mc",
                          solver="tests/fv1d.py", thresholds=list(THRESHOLDS),
                          primary_threshold=PRIMARY), ratios={})
    for ratio in args.ratios:
        s = setup(ratio)
        base = round((s["hi"] - s["lo"]) / args.coarsest)
        levels, k = [], 0
        while True:
            dx = (s["hi"] - s["lo"]) / (base * 2**k)
            finest = dx / 2 < args.finest * (1 - 1e-6)
            level, series = run(ratio, base * 2**k, keep_series=finest)
            levels.append(level)
            print(f"ratio {ratio}: dx {dx:.6f}, {level['steps']} steps, "
                  f"{level['seconds']} s", flush=True)
            if finest:
                break
            k += 1
        ref = law(ratio)
        extrapolated = {}
        for thr in THRESHOLDS:
            for name in DEFINITIONS:
                rich = richardson([lv["runup"][f"{thr:g}"][name] for lv in levels])
                if rich is not None:
                    rich["ratio_to_law"] = rich["value"] / ref
                extrapolated[f"{name}@{thr:g}"] = rich
        finest_level = levels[-1]["runup"][f"{PRIMARY:g}"]
        out["ratios"][f"{ratio:g}"] = dict(
            law=ref, levels=levels, extrapolated=extrapolated,
            finest={name: finest_level[name] for name in DEFINITIONS},
            finest_ratio_to_law={name: finest_level[name] / ref for name in DEFINITIONS},
            shoreline_series=subsample(series))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    print_table(out)


def print_table(out):
    for key, r in out["ratios"].items():
        print(f"\nH/d = {key}: law R/d = {r['law']:.5f}; R / law per wet threshold "
              "(z at the last wet cell | surface there | interpolated bed)")
        print(f"{'dx':>9} {'cells':>6} " + " ".join(f"{f'h > {t:g}':>22}" for t in THRESHOLDS))
        for lv in r["levels"]:
            cols = []
            for t in THRESHOLDS:
                v = lv["runup"][f"{t:g}"]
                cols.append("/".join(f"{v[n] / r['law']:.4f}" for n in DEFINITIONS))
            print(f"{lv['dx']:9.6f} {lv['cells']:6d} " + " ".join(f"{c:>22}" for c in cols))
        for name, rich in r["extrapolated"].items():
            if rich is not None:
                print(f"  Richardson {name}: {rich['value']:.5f} (order {rich['order']:.2f}, "
                      f"{rich['ratio_to_law']:.4f} x law)")
        print(f"  finest, h > {PRIMARY:g}: R = {r['finest']['z_last_wet']:.5f} "
              f"({r['finest_ratio_to_law']['z_last_wet']:.4f} x law)")


if __name__ == "__main__":
    main()
