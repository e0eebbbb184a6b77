"""The absorbing-layer study behind docs/absorbing-layers.md and the layer defaults.

Runs the paper's experiments and the parameter sweeps, writes docs/data/absorbing_study.json
and the figures in docs/figures/. Every number in docs/absorbing-layers.md comes from here.

    python examples/absorbing_study.py            # the whole study (about 10 min on 2 cores)
    python examples/absorbing_study.py --quick    # a smoke run with coarse settings
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import time

import numpy as np

import shallowsph as ss
from shallowsph.experiments import paper_pulse_1d, plot_paper_pulse

ROOT = pathlib.Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
DATA = ROOT / "docs" / "data"
G, H = 9.81, 1.0
C = math.sqrt(G * H)


def pulse_1d(layer, *, dx=0.1, w=1.5, a=0.01, length=60.0, until=40.0, window=None, **options):
    """Issue 3's 1D case: wall at x-, layer at x+, pulse at 3/4 X. Over the default 40 s both
    halves of the pulse meet the layer, and their two reflections can cross (R_A up to 2R)."""
    scene = ss.Scene(lo=(0.0,), hi=(length,), dx=dx, depth=H,
                     eta=lambda p: a * np.exp(-(((p[:, 0] - 0.75 * length) / w) ** 2)),
                     boundaries={"x-": "wall", "x+": layer})
    start = time.perf_counter()
    r = ss.reflection(scene, until=until, every=0.2, window=window, **options)
    return dict(R_A=r.amplitude, R_E=r.energy, energy_left=float(r.wave_energy[-1]),
                layer_share=r.layer_share, seconds=time.perf_counter() - start)


def pulse_2d(layer, *, dx=0.15, w=1.5, a=0.01, length=16.0, center=0.5, until=8.0,
             corners="sum", result=False, **options):
    """Issue 3's 2D case: a radial pulse in a square with a layer on every side. R_A is taken
    after the wave has left (residual), R_A_all over the whole run."""
    cx = center * length
    cy = 0.5 * length
    scene = ss.Scene(lo=(0.0, 0.0), hi=(length, length), dx=dx, depth=H,
                     eta=lambda p: a * np.exp(-((p[:, 0] - cx) ** 2 + (p[:, 1] - cy) ** 2) / w**2),
                     boundaries={s: layer for s in ("x-", "x+", "y-", "y+")}, corners=corners)
    far = math.hypot(max(center, 1 - center), 0.5) * length
    gone = min((far + 2 * w) / C, 0.9 * until)
    start = time.perf_counter()
    r = ss.reflection(scene, until=until, every=0.25, window=(gone, until), **options)
    out = dict(R_A=r.amplitude, R_A_all=float(np.max(np.abs(r.eta - r.eta_reference)) / r.incident),
               R_E=r.energy, energy_left=float(r.wave_energy[-1]), layer_share=r.layer_share,
               window=[gone, until], seconds=time.perf_counter() - start)
    if result:
        return out, r, scene
    return out


def stability(quick):
    """Wave energy left in the physical domain long after a pulse, per split-layer tangential
    share without the lattice filter, and for the default (no share, the filter): whether
    noise stays bounded (2D, layers on all sides, dx = 0.2, 12 m box)."""
    out = {}
    # --quick (the test suite's run) checks the default over 10 s; the figures in
    # docs/absorbing-layers.md come from the full run.
    # (at a coarser dx: the smoke run checks that the study runs, not its figures).
    times = (10,) if quick else (25, 50, 100, 150, 300)
    variants = {"default": {}}
    if not quick:
        variants.update({f"tangential {beta}": dict(tangential=beta, filter=0.0)
                         for beta in (0.0, 0.05, 0.1)})
    for beta, options in variants.items():
        lay = ss.AbsorbingLayer(3.0, **options)
        scene = ss.Scene(lo=(0.0, 0.0), hi=(12.0, 12.0), dx=0.4 if quick else 0.2, depth=H,
                         eta=lambda p: 0.01 * np.exp(-np.sum((p - 8.4) ** 2, axis=1) / 1.5**2),
                         boundaries={s: lay for s in ("x-", "x+", "y-", "y+")})
        sim = ss.Simulation(scene)
        e0 = sim.diagnostics()["wave_energy"]
        row = {}
        for t in times:
            sim.run(until=float(t), progress=False)
            row[str(t)] = sim.diagnostics()["wave_energy"] / e0
        out[beta] = row
        print("stability", beta, row, flush=True)
    return out


def layer(width, **kw):
    return ss.AbsorbingLayer(width=width, **kw)


def sigma_for(k, width):
    return k * C / width


def run(quick: bool):
    FIGURES.mkdir(parents=True, exist_ok=True)
    DATA.mkdir(parents=True, exist_ok=True)
    w = 1.5
    results = {"meta": {"g": G, "H": H, "c": C, "w": w, "quick": quick,
                        "shallowsph": ss.__version__}}
    dx1 = 0.2 if quick else 0.1
    dx2 = 0.5 if quick else 0.15

    # -- Fig. 1 / Fig. 2 of the seed -------------------------------------------------------
    paper = paper_pulse_1d(dx=0.2 if quick else 0.1)
    plot_paper_pulse(paper, str(FIGURES / "paper_fig1_fig2.png"))
    results["paper"] = dict(reflection=paper.reflection, energy_left=paper.energy_left,
                            budget=paper.volume_budget_error, particles=paper.particles)
    print("paper", results["paper"], flush=True)

    profiles = {
        "shifted_hyperbolic": dict(profile="shifted_hyperbolic"),
        "hyperbolic": dict(profile="hyperbolic"),
        "linear k=10": dict(profile="polynomial", order=1, k=10),
        "quadratic k=10": dict(profile="polynomial", order=2, k=10),
        "quadratic k=30": dict(profile="polynomial", order=2, k=30),
        "constant k=3": dict(profile="constant", k=3),
    }

    def make(width, spec, **extra):
        spec = dict(spec)
        k = spec.pop("k", None)
        if k is not None:
            spec["sigma_max"] = sigma_for(k, width)
        spec.update(extra)
        return layer(width, **spec)

    # -- 1D: width x profile ---------------------------------------------------------------
    widths = [2] if quick else [0.5, 1, 2, 4]
    table = {}
    # --quick (the test suite's run) takes every branch once: the tables of
    # docs/absorbing-layers.md come from the full run.
    for name, spec in (list(profiles.items())[:2] if quick else profiles.items()):
        for n in widths:
            table[f"{name} | {n}w"] = pulse_1d(make(n * w, spec), dx=dx1)
            print("1d", name, n, table[f"{name} | {n}w"]["R_A"], flush=True)
    results["1d_width_profile"] = table

    # -- 1D: sigma_max sweep against the continuum law -------------------------------------
    sweep = {}
    for order in (1, 2):
        for k in ((10,) if quick else (0.5, 1, 2, 3, 5, 10, 20, 50, 100, 1000)):
            lay = make(2 * w, dict(profile="polynomial", order=order, k=k))
            # Only the first half's reflection (before the second half arrives at 30 s).
            out = pulse_1d(lay, dx=dx1, window=(0.0, 25.0))
            out["continuum"] = lay.continuum_reflection()
            sweep[f"order {order} | k={k}"] = out
            print("sweep", order, k, out["R_A"], out["continuum"], flush=True)
    results["1d_sigma_sweep"] = sweep

    # -- 1D: damped fields, formulation, resolution ----------------------------------------
    default = ss.AbsorbingLayer(2 * w)
    results["1d_damp"] = {d: pulse_1d(make(2 * w, {}, damp=d), dx=dx1) for d in ("both", "velocity", "depth")}
    results["1d_formulation"] = {
        "continuity, difference": pulse_1d(default, dx=dx1, formulation="continuity", pressure="difference"),
        "continuity, symmetric": pulse_1d(default, dx=dx1, formulation="continuity", pressure="symmetric"),
        "summation (unsplit sink)": pulse_1d(make(2 * w, {}, split=False), dx=dx1, formulation="summation"),
    }
    results["1d_resolution"] = {
        f"{name} | dx={dx}": pulse_1d(make(2 * w, spec), dx=dx)
        for dx in ((0.2,) if quick else (0.2, 0.1, 0.05))
        for name, spec in (("default", {}), ("shifted_hyperbolic", profiles["shifted_hyperbolic"]))
    }
    results["1d_amplitude"] = {
        f"a/H={a}": pulse_1d(default, dx=dx1, a=a)
        for a in ((0.01,) if quick else (0.001, 0.01, 0.05, 0.1))
    }
    print("1d done", flush=True)

    # -- 2D: split vs unsplit, profiles, corners, oblique incidence, width ------------------
    two = {}
    # --quick (the test suite's run) keeps one profile, one centre, one share, one corner rule
    # and one width: every branch runs, the tables of docs/absorbing-layers.md come from the
    # full run.
    for name in (("linear k=10",) if quick else ("linear k=10", "shifted_hyperbolic",
                                                   "quadratic k=10")):
        for split in (True, False):
            for center in ((0.5,) if quick else (0.5, 0.3)):
                key = f"{name} | {'split' if split else 'unsplit'} | centre {center}"
                two[key] = pulse_2d(make(2 * w, profiles[name], split=split), dx=dx2, center=center)
                print("2d", key, two[key]["R_A"], flush=True)
    for beta in (() if quick else (0.0, 0.02, 0.05, 0.1, 0.3)):
        key = f"linear k=10 | split, tangential {beta}"
        two[key] = pulse_2d(make(2 * w, profiles["linear k=10"], tangential=beta, filter=0.0),
                            dx=dx2)
        print("2d", key, two[key]["R_A"], flush=True)
    for corners in (("max",) if quick else ("sum", "max")):
        key = f"linear k=10 | unsplit | corners {corners}"
        two[key] = pulse_2d(make(2 * w, profiles["linear k=10"], split=False), dx=dx2, corners=corners)
    for n in (() if quick else (1, 4)):
        key = f"linear k=10 | split | width {n}w"
        two[key] = pulse_2d(make(n * w, profiles["linear k=10"]), dx=dx2)
    results["2d"] = two
    results["stability"] = stability(quick)
    out, r, scene = pulse_2d(default, dx=dx2, result=True)
    results["2d_default"] = out
    plot_2d(r, scene)
    plot_sweep(sweep)
    plot_width(table)
    (DATA / "absorbing_study.json").write_text(json.dumps(results, indent=1))
    (FIGURES.parent / "absorbing-tables.md").write_text(tables(results))
    print("wrote", DATA / "absorbing_study.json", "and", FIGURES.parent / "absorbing-tables.md")


def tables(results) -> str:
    """Every measured row as markdown tables (docs/absorbing-tables.md)."""
    out = ["# Absorbing-layer study: all measured rows", "",
           "Written by `python examples/absorbing_study.py` from docs/data/absorbing_study.json. "
           "R_A: largest |eta_layer - eta_infinity| in the physical domain over the incident "
           "amplitude; R_E: energy of that difference over the initial wave energy; energy left: "
           "wave energy in the domain at the end over its initial value; layer share: fraction "
           "of the particles in the layers (the layer's cost).", ""]
    p = results["paper"]
    out += ["## The paper's experiment (Fig. 1 / Fig. 2)", "",
            f"Reflection {100 * p['reflection']:.3f} % of the incident amplitude, energy left "
            f"{p['energy_left']:.1e}, water budget error {p['budget']:.1e}, particles {p['particles']}.", ""]
    sections = [("1D: profile and width", "1d_width_profile"), ("1D: sigma_max", "1d_sigma_sweep"),
                ("1D: damped fields", "1d_damp"), ("1D: formulation", "1d_formulation"),
                ("1D: resolution", "1d_resolution"), ("1D: amplitude (nonlinearity)", "1d_amplitude"),
                ("2D: radial pulse in a square, layers on all sides", "2d")]
    for title, key in sections:
        rows = results[key]
        extra = "continuum" if key == "1d_sigma_sweep" else ("R_A_all" if key == "2d" else None)
        head = "| case | R_A | R_E | energy left | layer share |" + (f" {extra} |" if extra else "")
        out += [f"## {title}", "", head, "|" + "---|" * (head.count("|") - 1)]
        for name, r in rows.items():
            line = (f"| {name} | {r['R_A']:.2e} | {r['R_E']:.1e} | {r['energy_left']:.1e} | "
                    f"{r['layer_share']:.2f} |")
            if extra:
                line += f" {r[extra]:.2e} |"
            out.append(line)
        out.append("")
    st = results["stability"]
    times = list(next(iter(st.values())).keys())
    out += ["## Long-run stability (2D, wave energy in the domain over its initial value)", "",
            "| split layer | " + " | ".join(f"t = {t} s" for t in times) + " |",
            "|" + "---|" * (len(times) + 1)]
    for name, row in st.items():
        out.append(f"| {name} | " + " | ".join(f"{row[t]:.1e}" for t in times) + " |")
    out.append("")
    d = results["2d_default"]
    out += ["## 2D default", "", f"R_A after the wave left {d['R_A']:.2e}, over the whole run "
            f"{d['R_A_all']:.2e}, R_E {d['R_E']:.1e}, layer share {d['layer_share']:.2f}.", ""]
    return "\n".join(out)


def plot_sweep(sweep):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for order, color in ((1, "C0"), (2, "C1")):
        rows = [(float(k.split("k=")[1]), v) for k, v in sweep.items() if k.startswith(f"order {order}")]
        ks = [k for k, _ in rows]
        ax.loglog(ks, [v["R_A"] for _, v in rows], "o-", color=color, label=f"SPH, order {order}")
        ax.loglog(ks, [max(v["continuum"], 1e-12) for _, v in rows], "--", color=color,
                  label=f"continuum exp(-2/c ∫σ), order {order}")
    ax.set(xlabel="sigma_max L / c", ylabel="R_A", ylim=(1e-5, 2), title="1D, layer 2w: SPH against the continuum law")
    ax.legend(fontsize=8)
    fig.savefig(FIGURES / "sigma_sweep.png", dpi=110)
    plt.close(fig)


def plot_width(table):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    names = sorted({k.split(" | ")[0] for k in table})
    for name in names:
        rows = [(float(k.split(" | ")[1][:-1]), v) for k, v in table.items() if k.startswith(name + " |")]
        ax.semilogy([n for n, _ in rows], [v["R_A"] for _, v in rows], "o-", label=name)
    ax.set(xlabel="layer width / pulse width w", ylabel="R_A", title="1D reflection against layer width")
    ax.axhline(0.01, color="k", lw=0.6, ls=":")
    ax.legend(fontsize=8)
    fig.savefig(FIGURES / "width_profile.png", dpi=110)
    plt.close(fig)


def plot_2d(r, scene):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = scene.counts[0]
    picks = [0, len(r.t) // 4, len(r.t) // 2, len(r.t) - 1]
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.6), constrained_layout=True)
    extent = (scene.lo[0], scene.hi[0], scene.lo[1], scene.hi[1])
    for col, k in enumerate(picks):
        eta = r.eta[k].reshape(n, n)
        res = (r.eta[k] - r.eta_reference[k]).reshape(n, n)
        lim = max(np.max(np.abs(eta)), 1e-12)
        a = axes[0, col].imshow(eta, origin="lower", extent=extent, cmap="RdBu_r", vmin=-lim, vmax=lim)
        axes[0, col].set_title(f"eta, t = {r.t[k]:.2f} s")
        fig.colorbar(a, ax=axes[0, col], shrink=0.8)
        lim = max(np.max(np.abs(res)), 1e-12)
        b = axes[1, col].imshow(res, origin="lower", extent=extent, cmap="PuOr", vmin=-lim, vmax=lim)
        axes[1, col].set_title(f"eta - eta_infinity (max {lim / r.incident:.2%} of incident)")
        fig.colorbar(b, ax=axes[1, col], shrink=0.8)
    fig.suptitle("2D radial pulse, default layers 2w on all sides (split form)")
    fig.savefig(FIGURES / "pulse_2d.png", dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="coarse smoke run")
    parser.add_argument("--outdir", type=pathlib.Path, default=ROOT / "docs",
                        help="where the figures, data and tables go (default: docs/)")
    args = parser.parse_args()
    FIGURES, DATA = args.outdir / "figures", args.outdir / "data"
    run(args.quick)
