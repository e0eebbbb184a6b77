"""The coast's validation cases (issue 15), each run from its scene file in examples/, against
its exact solution or a converged grid solution, with a figure and a line of the table in
docs/coast.md.

    python examples/coast_validation.py                 # full resolution (a few minutes)
    python examples/coast_validation.py --quick         # coarse and short, for the tests
    python examples/coast_validation.py --only runup_1d --outdir /tmp/figures

Cases: ritter_1d (Ritter's dry dam break), thacker_planar_1d and thacker_radial_2d (Thacker's
oscillations, surface and shoreline), runup_1d (a solitary wave on a 1:19.85 beach, against
Synolakis' law and bench/runup_reference.py's finite-volume solution) and lake_bump_2d (a
lake at rest over a bump).
"""

import argparse
import json
import math
import pathlib

import numpy as np

import shallowsph as ss
from shallowsph import plot

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
G = 9.81


def _load(name, quick):
    """The scene file `name`, coarser (twice the spacing) when `quick`."""
    path = HERE / f"{name}.toml"
    sf = ss.scenefile.load(path)
    if quick:
        sf = ss.scenefile.load(path, overrides={"scene.dx": 2 * sf.scene.dx})
    return sf, sf.make_simulation()


def ritter(quick, plt):
    """The scene file's run, and the same with its front refined (``split_spacing=1.2``,
    which keeps the free edge's invariant bound): the inset shows the fronts."""
    sf, sim = _load("ritter_1d", quick)
    refined = sf.make_simulation(split_spacing=1.2)
    h0, until = 1.0, 0.5 if quick else float(sf.run["until"])
    fig, ax = plt.subplots(figsize=(7, 3.6))
    inset = ax.inset_axes([0.6, 0.2, 0.36, 0.36])
    errors = []
    x = np.linspace(-8.0, 12.0, 4001)
    for t in np.linspace(until / 4, until, 4):
        exact, _ = ss.analysis.ritter(x, t, h0)
        wet = exact > 0
        for run, style in ((sim, "C0--"), (refined, "C1:")):
            run.run(until=t)
            depth = np.nan_to_num(run.depth_at(x[:, None]))
            if run is sim:
                errors.append(float(np.mean(np.abs(depth[wet] - exact[wet]))) / h0)
            for axes in (ax, inset):
                axes.plot(x, depth, style, lw=1.2)
        for axes in (ax, inset):
            axes.plot(x, exact, "k-", lw=0.8)
    front = 2 * math.sqrt(G * h0) * until
    lead = float(sim.particles()["position"][:, 0].max())
    lead_refined = float(refined.particles()["position"][:, 0].max())
    ax.plot([], [], "k-", lw=0.8, label="Ritter (exact)")
    ax.plot([], [], "C0--", label=f"shallowsph, dx = {sf.scene.dx} m")
    ax.plot([], [], "C1:", label="the same, split_spacing = 1.2")
    ax.set(xlim=(-6, 9), xlabel="x [m]", ylabel="depth [m]",
           title=f"Ritter's dry dam break, t = {until / 4:g} ... {until:g} s")
    inset.set(xlim=(0.7 * front, 1.02 * front), ylim=(0.0, 0.02))
    inset.set_title("the front at the last time", fontsize=8)
    inset.tick_params(labelsize=7)
    ax.legend(loc="upper right", fontsize=8)
    return fig, {"depth error / h0": max(errors), "leading particle behind the front": 1 - lead / front,
                 "refined: leading particle behind the front": 1 - lead_refined / front}


def thacker_planar(quick, plt):
    sf, sim = _load("thacker_planar_1d", quick)
    a, h0, amplitude = 1.0, 0.5, 0.5
    omega = math.sqrt(2 * G * h0) / a
    period = 2 * math.pi / omega
    until = period if quick else float(sf.run["until"])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6.5))
    xs = np.linspace(-2.0, 2.0, 801)
    bed = h0 * (xs**2 / a**2 - 1.0)
    top.fill_between(xs, bed, -0.6, color="0.8", label="bed")
    times, shores, exact_shores, errors = [], [], [], []
    snapshots = set(np.round(np.linspace(0, until, 5)[1:], 6))
    for t in np.linspace(until / 48, until, 48):
        sim.run(until=t)
        surface, _, (left, right) = ss.analysis.thacker_planar(xs, t, a, h0, amplitude)
        inner = np.linspace(left + 2 * sf.scene.dx, right - 2 * sf.scene.dx, 200)
        eta = ss.analysis.thacker_planar(inner, t, a, h0, amplitude)[0]
        errors.append(float(np.nanmean(np.abs(sim.surface_at(inner[:, None]) - eta))))
        x = sim.particles()["position"][:, 0]
        times.append(t)
        shores.append((x.min(), x.max()))
        exact_shores.append((left, right))
        if round(t, 6) in snapshots or t == until:
            wet = surface > bed
            top.plot(xs[wet], surface[wet], "k-", lw=0.8)
            p = sim.particles()
            order = np.argsort(p["position"][:, 0])
            top.plot(p["position"][order, 0], (p["depth"] + p["bed"])[order], "C0--", lw=1.2)
    top.plot([], [], "k-", lw=0.8, label="Thacker (exact)")
    top.plot([], [], "C0--", label=f"shallowsph, dx = {sf.scene.dx} m")
    top.set(xlim=(-1.6, 1.6), ylim=(-0.55, 0.3), xlabel="x [m]", ylabel="elevation [m]",
            title="Thacker's planar oscillation: surface at four times")
    top.legend(loc="upper center", ncol=3, fontsize=8)
    shores, exact_shores = np.array(shores), np.array(exact_shores)
    for k, side in enumerate(("left", "right")):
        bottom.plot(times, exact_shores[:, k], "k-", lw=0.8)
        bottom.plot(times, shores[:, k], "C0.", ms=3)
    bottom.set(xlabel="t [s]", ylabel="shoreline x [m]",
               title="shorelines (outermost particles) against the exact ones")
    tilt = amplitude * omega / G * a
    return fig, {"surface error / tilt": float(np.mean(errors)) / tilt,
                 "shoreline error / dx": float(np.max(np.abs(shores - exact_shores))) / sf.scene.dx}


def thacker_radial(quick, plt):
    sf, sim = _load("thacker_radial_2d", quick)
    a, h0, r0 = 1.0, 0.1, 0.8
    omega = math.sqrt(8 * G * h0) / a
    period = 2 * math.pi / omega
    until = 0.5 * period if quick else float(sf.run["until"])
    radial = lambda r, t: ss.analysis.thacker_radial(r, t, a, h0, r0)
    centre = [radial(np.zeros(1), t)[0][0] for t in np.linspace(0.0, period, 64)]
    amplitude = 0.5 * (max(centre) - min(centre))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6.5))
    rs = np.linspace(0.0, 1.6, 400)
    top.fill_between(rs, h0 * (rs**2 / a**2 - 1), -0.12, color="0.8", label="bed")
    dx = sf.scene.dx
    times, shore, exact_shore, errors = [], [], [], []
    for k, t in enumerate(np.linspace(until / 24, until, 24)):
        sim.run(until=t)
        edge = radial(np.zeros(1), t)[2]
        r = np.linspace(0.0, edge - 2 * dx, 100)
        eta = sim.surface_at(np.c_[r, np.zeros_like(r)])
        errors.append(float(np.nanmean(np.abs(eta - radial(r, t)[0]))))
        x = sim.particles()["position"]
        times.append(t)
        shore.append(float(np.hypot(x[:, 0], x[:, 1]).max()))
        exact_shore.append(edge)
        if k % 6 == 5:
            top.plot(r, radial(r, t)[0], "k-", lw=0.8)
            top.plot(r, eta, "C0--", lw=1.2)
    top.plot([], [], "k-", lw=0.8, label="Thacker (exact)")
    top.plot([], [], "C0--", label=f"shallowsph, dx = {dx} m")
    top.set(xlim=(0, 1.4), ylim=(-0.11, 0.06), xlabel="r [m] (along y = 0)",
            ylabel="elevation [m]", title="Thacker's radial oscillation: surface at four times")
    top.legend(loc="upper left", fontsize=8)
    bottom.plot(times, exact_shore, "k-", lw=0.8, label="exact")
    bottom.plot(times, shore, "C0.", ms=4, label="outermost particle")
    bottom.set(xlabel="t [s]", ylabel="shoreline radius [m]")
    bottom.legend(fontsize=8)
    return fig, {"surface error / amplitude": float(np.mean(errors)) / amplitude,
                 "shoreline error / dx": float(np.max(np.abs(np.subtract(shore, exact_shore)))) / dx}


def runup(quick, plt):
    sf, sim = _load("runup_1d", quick)
    d, cot, ratio = 1.0, 19.85, 0.019
    law = 2.831 * math.sqrt(cot) * ratio**1.25 * d
    until = 4.0 if quick else float(sf.run["until"])
    times, shore = [], []
    while sim.time < until - 1e-9:
        sim.run(until=min(until, sim.time + 0.05))
        p = sim.particles()
        times.append(sim.time)
        shore.append(float(p["bed"][np.argmax(p["position"][:, 0])]))
    reference = json.loads((ROOT / "docs/data/runup_reference.json").read_text())
    fv = reference["ratios"][str(ratio)]
    series = fv["shoreline_series"]
    fig, ax = plt.subplots(figsize=(7, 3.6))
    finest = fv["levels"][-1]["dx"]
    ax.plot(series["t"], series["z"], "k-", lw=0.8,
            label=f"finite volume, dx = {finest:g} m (shoreline at h > {series['threshold']:g} m)")
    ax.plot(times, shore, "C0-", lw=1.2, label=f"shallowsph, dx = {sf.scene.dx} m")
    ax.axhline(law, color="C3", lw=0.8, ls=":", label="Synolakis' law")
    ax.set(xlabel="t [s]", ylabel="shoreline elevation [m]",
           title="Solitary wave (H/d = 0.019) on a 1:19.85 beach")
    ax.legend(fontsize=8)
    top = max(shore)
    grid = fv["extrapolated"]["eta_last_wet@1e-05"]["value"]
    film = fv["extrapolated"]["z_last_wet@0.001"]["value"]
    return fig, {"runup / law - 1": top / law - 1, "runup / grid solution - 1": top / grid - 1,
                 "runup / grid's 1 mm film - 1": top / film - 1}


def lake(quick, plt):
    sf, sim = _load("lake_bump_2d", quick)
    until = 5.0 if quick else float(sf.run["until"])
    times, speeds = [], []
    for t in np.linspace(until / 40, until, 40):
        sim.run(until=t)
        times.append(t)
        speeds.append(float(np.max(np.linalg.norm(sim.particles()["velocity"], axis=1))))
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.semilogy(times, np.maximum(speeds, 1e-18), "C0.-")
    ax.set(xlabel="t [s]", ylabel="max |v| [m/s]", ylim=(1e-18, 1e-8),
           title=f"Lake at rest over a bump, 2D, dx = {sf.scene.dx} m ({sim.steps} steps)")
    return fig, {"max |v| [m/s]": max(speeds), "steps": sim.steps}


CASES = {"ritter_1d": ritter, "thacker_planar_1d": thacker_planar,
         "thacker_radial_2d": thacker_radial, "runup_1d": runup, "lake_bump_2d": lake}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="twice the spacing, short runs")
    parser.add_argument("--only", nargs="+", choices=sorted(CASES), default=sorted(CASES))
    parser.add_argument("--outdir", type=pathlib.Path, default=ROOT / "docs" / "figures")
    args = parser.parse_args(argv)
    plt = plot._plt()
    args.outdir.mkdir(parents=True, exist_ok=True)
    for name in args.only:
        fig, figures = CASES[name](args.quick, plt)
        fig.tight_layout()
        path = args.outdir / f"coast_{name}.png"
        plot.save(fig, path)
        plt.close(fig)
        print(f"{name:18s} " + ", ".join(f"{k} = {v:.3g}" for k, v in figures.items()) + f"  -> {path}")


if __name__ == "__main__":
    main()
