"""The scheme study of issue 11: every candidate scheme on every case, one table.

    python bench/scheme_study.py                      # all candidates, all cases (~30 min)
    python bench/scheme_study.py --quick              # coarse and short (~3 min)
    python bench/scheme_study.py --only riemann-consistent --cases still2d,gauss2d
    python bench/scheme_study.py --json docs/data/scheme_study.json

Cases (docs/scheme.md says why each and what it targets):

- ``still2d``: a 20 m x 20 m basin, 1 m deep, dx = 0.2 m, walls, a 1e-6 m bump, 60 s (10 s
  with --quick):
  max |v| and the growth of total and wave energy (linear theory: |v| ~ 1e-5 m/s).
- ``gauss2d``: a radial Gaussian (H = 1, a = 0.01, w = 1) in the centre of a 20 m walled box,
  t = 2.5 s, at dx = 0.2, 0.1, 0.05 against a fine radial finite-volume solution: max error
  over four rays / the wave peak, and the ratio per halving of dx.
- ``pulse1d``: a = 1e-3, w = 1, dx = 0.05, t = 4 s against d'Alembert: max |error| / a.
- ``stoker``: dam break 1.0 | 0.5 at dx = 0.01, t = 1 s: mean |error| over the disturbed
  region (|x| < c t + 1) / h_left at dx = 0.04 ... 0.005 and its order; 1.0 | 0.01 at
  dx = 0.02 (does it reach its end time).
- ``bore_layers``: the 1.0 | 0.5 dam break with 2 m layers on both ends, 1D, to t = 8 s: does
  it run, and the depth and velocity left once both waves have gone (Stoker: h* = 0.727 m,
  u* = 0.92 m/s); unsplit layers for the summation candidates.
- ``momentum``: a 2D periodic box with a moving hump: the drift of total momentum.
- ``cylinder_layers``: a 2D cylinder dam break inside layers against an unbounded run (about
  4 minutes per candidate: the unbounded box has 86k particles).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

import shallowsph as ss

G = 9.81

#: The candidates: name -> Simulation keyword arguments.
CANDIDATES = {
    # The default since finding 7 (formulation "auto": Riemann, background = smallest depth)
    # and the presets on it.
    "default": dict(),
    "default-fast": dict(preset="fast"),
    "default-accurate": dict(preset="accurate"),
    "default-h1.5": dict(smoothing=1.5, cfl=0.2),  # the old "accurate" preset on the default
    "summation": dict(formulation="summation"),  # the old default without layers
    "summation-accurate": dict(formulation="summation", smoothing=1.5, cfl=0.2),
    "continuity-difference": dict(formulation="continuity", pressure="difference"),
    "continuity-symmetric": dict(formulation="continuity", pressure="symmetric"),
    "summation-h2": dict(formulation="summation", smoothing=2.0),
    "summation-viscous": dict(formulation="summation", switch=None, alpha=1.0),
    "summation-reconstructed": dict(formulation="summation", switch=None, alpha=1.0,
                                    reconstruct=True),
    "riemann-conservative": dict(formulation="riemann", pressure="symmetric", viscosity="none",
                                 switch=None, alpha=0.0),
    "riemann-consistent": dict(formulation="riemann", pressure="difference", viscosity="none",
                               switch=None, alpha=0.0),
    # "min-depth": the scene's smallest initial depth (see `_options_for`).
    "continuity-background": dict(formulation="continuity", pressure="symmetric",
                                  background_depth="min-depth"),
    "riemann-background": dict(formulation="riemann", pressure="symmetric", viscosity="none",
                               switch=None, alpha=0.0, background_depth="min-depth"),
}


def _options_for(scene, options):
    """The candidate's options for `scene`: a background depth of "min-depth" becomes the
    scene's smallest initial depth (the still depth of a lake; the shallow side of a dam)."""
    if options.get("background_depth") == "min-depth":
        depth = float(np.min(scene.initial_state()["depth"]))
        options = dict(options, background_depth=depth)
    return options


class _Refused(Exception):
    """What a case reports for a candidate that refuses the scene."""


def _run(scene, options, until, **run):
    try:
        sim = ss.Simulation(scene, **_options_for(scene, options))
    except ValueError as exc:
        raise _Refused(f"refused: {exc}") from None
    start = time.perf_counter()
    try:
        sim.run(until=until, **run)
        status = "ok"
    except ss.SimulationDiverged as exc:
        status = f"diverged at t = {sim.time:.3g} s"
        print(f"    {exc}", file=sys.stderr)
    return sim, status, time.perf_counter() - start


def still2d(options, quick):
    until = 10.0 if quick else 60.0
    bump = lambda p: 1e-6 * np.exp(-((p[:, 0] - 10.0) ** 2 + (p[:, 1] - 10.0) ** 2))
    scene = ss.Scene(lo=(0.0, 0.0), hi=(20.0, 20.0), dx=0.2, depth=1.0, eta=bump)
    sim = ss.Simulation(scene, **_options_for(scene, options))
    e0 = sim.diagnostics()
    vmax, wave_max, energy_max = 0.0, e0["wave_energy"], e0["energy"]
    status, start = "ok", time.perf_counter()
    try:
        for t in np.arange(5.0, until + 1e-9, 5.0):
            sim.run(until=float(t))
            p, d = sim.particles(), sim.diagnostics()
            vmax = max(vmax, float(np.max(np.linalg.norm(p["velocity"], axis=1))))
            wave_max = max(wave_max, d["wave_energy"])
            energy_max = max(energy_max, d["energy"])
    except ss.SimulationDiverged:
        status = f"diverged at t = {sim.time:.3g} s"
    return dict(status=status, until=until, max_speed=vmax,
                energy_growth=(energy_max - e0["energy"]) / e0["energy"],
                wave_energy_ratio=wave_max / e0["wave_energy"],
                seconds=time.perf_counter() - start)


_REFERENCE = {}


def _radial_reference(until):
    if until not in _REFERENCE:
        _REFERENCE[until] = ss.analysis.radial_shallow_water(lambda r: 1.0 + 0.01 * np.exp(-r**2),
                                                 until=until, r_max=10.0, dr=2.5e-3)
    return _REFERENCE[until]


def gauss2d(options, quick):
    until = 2.5
    r_ref, h_ref, _ = _radial_reference(until)
    peak = float(np.max(h_ref[r_ref > 2.0]) - 1.0)
    out = {}
    for dx in ([0.2, 0.1] if quick else [0.2, 0.1, 0.05]):
        scene = ss.Scene(lo=(0.0, 0.0), hi=(20.0, 20.0), dx=dx, depth=1.0,
                         eta=lambda p: 0.01 * np.exp(-((p[:, 0] - 10) ** 2 + (p[:, 1] - 10) ** 2)))
        sim, status, seconds = _run(scene, options, until)
        s = np.linspace(0.0, 9.5, 381)
        errors = []
        for angle in (0.0, 0.5 * math.pi, 0.25 * math.pi, 0.75 * math.pi):
            pts = np.column_stack([10 + s * math.cos(angle), 10 + s * math.sin(angle)])
            errors.append(np.nanmax(np.abs(sim.depth_at(pts) - np.interp(s, r_ref, h_ref))))
        out[str(dx)] = dict(status=status, error=float(max(errors)) / peak, seconds=seconds,
                            particles=len(sim), steps=sim.steps)
    return out


def pulse1d(options, quick):
    a, w = 1e-3, 1.0
    f = lambda x: a * np.exp(-((x / w) ** 2))
    scene = ss.Scene(lo=(-20.0,), hi=(20.0,), dx=0.05, depth=1.0, eta=lambda p: f(p[:, 0]))
    sim, status, seconds = _run(scene, options, 4.0)
    p = sim.particles()
    eta, _ = ss.analysis.dalembert(p["position"][:, 0], 4.0, f)
    return dict(status=status, error=float(np.max(np.abs(p["depth"] - 1.0 - eta))) / a,
                seconds=seconds)


def _dam(h_left, h_right, dx, layers=False, split=True):
    boundaries = {}
    if layers:
        boundaries = {s: ss.AbsorbingLayer(width=2.0, split=split) for s in ("x-", "x+")}
    return ss.Scene(lo=(-10.0,), hi=(10.0,), dx=dx,
                    depth=lambda p: np.where(p[:, 0] < 0.0, h_left, h_right),
                    boundaries=boundaries)


def stoker(options, quick):
    out = {}
    for dx in ([0.02] if quick else [0.04, 0.02, 0.01, 0.005]):
        sim, status, seconds = _run(_dam(1.0, 0.5, dx), options, 1.0)
        p = sim.particles()
        x = p["position"][:, 0]
        h, _ = ss.analysis.stoker(x, 1.0, 1.0, 0.5)
        disturbed = np.abs(x) < 1.0 * math.sqrt(G) * 1.0 + 1.0
        out[str(dx)] = dict(status=status, seconds=seconds,
                            error=float(np.mean(np.abs(p["depth"][disturbed] - h[disturbed]))))
    dxs = sorted(float(k) for k in out)
    if len(dxs) > 1:
        e = [out[str(d)]["error"] for d in dxs]
        out["order"] = float(np.polyfit(np.log(dxs), np.log(e), 1)[0])
    sim, status, _ = _run(_dam(1.0, 0.01, 0.02), options, 1.0)
    out["wet_dry_0.01"] = status
    return out


def bore_layers(options, quick):
    # The summation formulation takes unsplit layers only (split layers damp parts of an
    # evolved depth).
    split = options.get("formulation") != "summation"
    scene = _dam(1.0, 0.5, 0.02, layers=True, split=split)
    sim, status, seconds = _run(scene, options, 8.0)
    h_star, u_star = ss.analysis.stoker_star_state(1.0, 0.5)
    p = sim.particles()
    inside = ~p["in_layer"]
    return dict(status=status, seconds=seconds, split=split, h_star=h_star, u_star=u_star,
                depth_error=float(np.max(np.abs(p["depth"][inside] - h_star))) / h_star,
                velocity_error=float(np.max(np.abs(p["velocity"][inside, 0] - u_star))) / u_star)


def cylinder_layers(options, quick):
    """A 2D cylinder dam break (radius 1 m, 1.0 | 0.5 m, dx = 0.1) in a 6 m box with 2 m
    layers on every side, against the same run in a box its waves do not reach by the end
    (3 s): max |difference| over the box / the step, every 0.5 s."""
    until, dx = 3.0, 0.1
    step = lambda p: np.where(np.sum((p - 0.0) ** 2, axis=1) < 1.0, 0.5, 0.0)
    layered = ss.Scene(lo=(-3.0, -3.0), hi=(3.0, 3.0), dx=dx, depth=0.5, eta=step,
                       boundaries={s: ss.AbsorbingLayer(width=2.0)
                                   for s in ("x-", "x+", "y-", "y+")})
    far = 3.0 * math.sqrt(2.0) + math.sqrt(G * 1.0) * until + 1.0
    # The same lattice as the layered box (lo = -3 + a whole number of dx), so that the two
    # runs start from the same particles and differ only by the layers.
    far = 3.0 + math.ceil((far - 3.0) / dx) * dx
    unbounded = ss.Scene(lo=(-far, -far), hi=(far, far), dx=dx, depth=0.5, eta=step)
    g = np.linspace(-2.9, 2.9, 59)
    points = np.array([(a, b) for a in g for b in g])
    times = np.arange(0.5, until + 1e-9, 0.5)
    fields, statuses = [], []
    for scene in (layered, unbounded):
        sim = ss.Simulation(scene, **_options_for(scene, options))
        out, status = [], "ok"
        for t in times:
            try:
                sim.run(until=float(t))
            except ss.SimulationDiverged:
                status = f"diverged at t = {sim.time:.3g} s"
                break
            out.append(sim.depth_at(points))
        fields.append(out)
        statuses.append(status)
    errors = {f"{t:g}": float(np.nanmax(np.abs(a - b))) / 0.5
              for t, a, b in zip(times, *fields)}
    holes = {f"{t:g}": int(np.sum(np.isnan(a))) for t, a in zip(times, fields[0])}
    return dict(status=statuses[0], reference=statuses[1], error=errors, empty_points=holes)


def momentum(options, quick):
    scene = ss.Scene(lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.2, depth=1.0,
                     eta=lambda p: 0.05 * np.exp(-((p[:, 0] - 4) ** 2 + (p[:, 1] - 4) ** 2)),
                     velocity=lambda p: np.column_stack([0.1 + 0.02 * np.sin(p[:, 1]), 0 * p[:, 0]]),
                     boundaries={s: "periodic" for s in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene, **_options_for(scene, options))
    m0 = sim.diagnostics()["momentum"]
    status = "ok"
    try:
        sim.run(until=2.0)
    except ss.SimulationDiverged:
        status = "diverged"
    drift = np.abs(sim.diagnostics()["momentum"] - m0) / np.sum(sim.particles()["volume"])
    return dict(status=status, drift=float(np.max(drift)))


CASES = dict(still2d=still2d, gauss2d=gauss2d, pulse1d=pulse1d, stoker=stoker,
             bore_layers=bore_layers, momentum=momentum, cylinder_layers=cylinder_layers)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--only", help="comma-separated candidates")
    parser.add_argument("--cases", help="comma-separated cases")
    parser.add_argument("--json", help="write the results there")
    args = parser.parse_args(argv)
    names = args.only.split(",") if args.only else list(CANDIDATES)
    cases = args.cases.split(",") if args.cases else list(CASES)
    results = {}
    for name in names:
        results[name] = {}
        for case in cases:
            start = time.perf_counter()
            try:
                results[name][case] = CASES[case](CANDIDATES[name], args.quick)
            except _Refused as exc:
                results[name][case] = dict(status=str(exc))
            print(f"{name:24s} {case:12s} {time.perf_counter() - start:7.1f} s  "
                  f"{json.dumps(results[name][case], default=float)}", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(quick=args.quick, candidates=CANDIDATES, results=results), f,
                      indent=1, default=float)


if __name__ == "__main__":
    main()
