"""The speed/accuracy trade behind docs/tradeoffs.md and the presets.

For each knob, error against wall time on three problems with known answers:
- the linear pulse (H = 1, a = 1e-3, w = 1 m, t = 4 s) against d'Alembert,
- the Stoker dam break (1.0 | 0.5 m, t = 1 s) against the exact solution,
- a long periodic train of linear waves (50 wavelengths of travel): amplitude loss and phase
  error, the measure of numerical dissipation and dispersion;
and, from docs/data/absorbing_study.json (examples/absorbing_study.py), the absorbing layers'
reflection R_A against their cost for each width and profile.

    python examples/tradeoffs.py           # writes docs/data/tradeoffs.json, docs/figures/tradeoffs.png
    python examples/tradeoffs.py --quick

Wall times are single-process medians of 3 runs on this machine (2 threads); compare them
within one run, not across runs.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import statistics
import time

import numpy as np

import shallowsph as ss

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
G = 9.81


def timed(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return out, statistics.median(times)


def pulse(dx=0.05, **opts):
    a, w = 1e-3, 1.0
    f = lambda x: a * np.exp(-((x / w) ** 2))
    scene = ss.Scene(lo=(-20.0,), hi=(20.0,), dx=dx, depth=1.0, eta=lambda p: f(p[:, 0]))
    sim = ss.Simulation(scene, **opts)
    sim.run(until=4.0, progress=False)
    x = np.linspace(-19, 19, 3001)
    eta, _ = ss.analysis.dalembert(x, 4.0, f)
    return float(np.max(np.abs(sim.depth_at(x[:, None]) - 1.0 - eta)) / a)


def stoker(dx=0.01, **opts):
    scene = ss.Scene(lo=(-5.0,), hi=(5.0,), dx=dx, depth=0.5, eta=lambda p: np.where(p[:, 0] < 0, 0.5, 0.0))
    sim = ss.Simulation(scene, **opts)
    sim.run(until=1.0, progress=False)
    x = np.linspace(-4.9, 4.9, 2001)
    h, _ = ss.analysis.stoker(x, 1.0, 1.0, 0.5)
    return float(np.mean(np.abs(sim.depth_at(x[:, None]) - h)))


def wave_train(dx=0.1, wavelengths=50, **opts):
    """Amplitude loss and phase error of a right-going linear wave after 50 wavelengths."""
    # a = 1e-5 H keeps the train linear: at 1e-3 H it is halfway to breaking after 50
    # wavelengths (shock distance H / (1.5 k a) = 420 m), and harmonics drain the fundamental.
    lam, a, periods_box = 4.0, 1e-5, 4
    length = lam * periods_box
    k = 2 * math.pi / lam
    c = math.sqrt(G)
    scene = ss.Scene(lo=(0.0,), hi=(length,), dx=dx, depth=1.0,
                     eta=lambda p: a * np.cos(k * p[:, 0]),
                     velocity=lambda p: (c * a * np.cos(k * p[:, 0]))[:, None],
                     boundaries={"x-": "periodic", "x+": "periodic"})
    sim = ss.Simulation(scene, **opts)
    t = wavelengths * lam / c
    sim.run(until=t, progress=False)
    x = np.linspace(0, length, 801)[:-1]
    eta = sim.depth_at(x[:, None]) - 1.0
    # Project on cos/sin of the exact phase k (x - c t).
    phase = k * (x - c * t)
    cc, ss_ = 2 * np.mean(eta * np.cos(phase)), 2 * np.mean(eta * np.sin(phase))
    amplitude = math.hypot(cc, ss_) / a
    lag = math.atan2(ss_, cc)  # radians; > 0: the wave is ahead
    return dict(amplitude_loss=1 - amplitude, phase_error=lag / (2 * math.pi))


def run(quick):
    repeat = 1 if quick else 3
    knobs = {
        "default": {},
        "dx x2 (coarser)": dict(scale=2.0),
        "dx /2 (finer)": dict(scale=0.5),
        "cubic_spline": dict(kernel="cubic_spline"),
        "wendland_c4": dict(kernel="wendland_c4"),
        "smoothing 1.2": dict(smoothing=1.2),
        "smoothing 1.5": dict(smoothing=1.5),
        "smoothing 2.0": dict(smoothing=2.0),
        "cfl 0.15": dict(cfl=0.15),
        "cfl 0.6": dict(cfl=0.6),
        "float32": dict(precision="float32"),
        "wendland_c4, smoothing 1.5": dict(kernel="wendland_c4", smoothing=1.5),
        "summation (the old default)": dict(formulation="summation"),
        "summation, fixed h (symmetric)": dict(formulation="summation", smoothing_length="fixed",
                                               pressure="symmetric"),
        "summation, fixed h (difference)": dict(formulation="summation", smoothing_length="fixed",
                                                pressure="difference"),
        "continuity (difference)": dict(formulation="continuity", pressure="difference"),
        "continuity (symmetric)": dict(formulation="continuity", pressure="symmetric"),
        "riemann (difference)": dict(pressure="difference"),
        # The viscosity knobs act on the summation and continuity formulations only (the
        # Riemann scheme's dissipation is its solver's).
        "summation, monaghan alpha=0.1, no switch": dict(formulation="summation", switch=None,
                                                         alpha=0.1),
        "summation, monaghan alpha=1, no switch": dict(formulation="summation", switch=None,
                                                       alpha=1.0),
        "summation, lax_friedrichs": dict(formulation="summation", viscosity="lax_friedrichs",
                                          switch=None),
        "summation, no viscosity": dict(formulation="summation", viscosity="none"),
        "preset fast": dict(preset="fast"),
        "preset accurate": dict(preset="accurate"),
    }
    rows = {}
    for name, opts in knobs.items():
        opts = dict(opts)
        scale = opts.pop("scale", 1.0)
        row = {}
        for problem, fn, dx in (("pulse", pulse, 0.05), ("stoker", stoker, 0.01), ("train", wave_train, 0.1)):
            if quick:  # a smoke run of every knob: the table comes from the full run
                dx *= 4 if problem == "stoker" else 2
            try:
                value, seconds = timed(lambda: fn(dx=dx * scale, **opts), repeat)
            except ss.ShallowSphError as exc:  # a setting that diverges is a result too
                value, seconds = f"diverged: {exc}", math.nan
            row[problem] = value
            row[f"{problem}_seconds"] = seconds
        rows[name] = row
        print(name, row, flush=True)
    (DOCS / "data").mkdir(parents=True, exist_ok=True)
    (DOCS / "figures").mkdir(parents=True, exist_ok=True)
    (DOCS / "data" / "tradeoffs.json").write_text(json.dumps(rows, indent=1))
    plot(rows)
    (DOCS / "tradeoffs-table.md").write_text(table(rows))


def table(rows):
    out = ["| setting | pulse error / a | time [s] | Stoker mean error [m] | time [s] | "
           "train amplitude loss | train phase error [wavelengths] | time [s] |",
           "|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        train = r["train"]
        t = (f"{train['amplitude_loss']:.2%} | {train['phase_error']:+.3f}" if isinstance(train, dict)
             else f"{train} | -")
        p = f"{r['pulse']:.2%}" if isinstance(r["pulse"], float) else r["pulse"]
        s = f"{r['stoker']:.4f}" if isinstance(r["stoker"], float) else r["stoker"]
        out.append(f"| {name} | {p} | {r['pulse_seconds']:.2f} | {s} | {r['stoker_seconds']:.2f} | "
                   f"{t} | {r['train_seconds']:.2f} |")
    return "\n".join(out) + "\n"


def plot(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(21, 5), constrained_layout=True)
    for ax, (problem, label) in zip(axes, (("pulse", "linear pulse: max error / a"),
                                           ("stoker", "Stoker: mean |error| [m]"),
                                           ("train", "wave train: amplitude loss"))):
        for name, r in rows.items():
            value = r[problem]
            if isinstance(value, dict):
                value = abs(value["amplitude_loss"])
            if not isinstance(value, float) or not math.isfinite(r[f"{problem}_seconds"]):
                continue
            ax.loglog(r[f"{problem}_seconds"], max(value, 1e-6), "o")
            ax.annotate(name, (r[f"{problem}_seconds"], max(value, 1e-6)), fontsize=6)
        ax.set(xlabel="wall time [s]", ylabel=label, title=label)
    plot_layers(axes[3])
    fig.suptitle("shallowsph: error against cost, one knob changed from the defaults at a time")
    fig.savefig(DOCS / "figures" / "tradeoffs.png", dpi=110)
    plt.close(fig)


def plot_layers(ax):
    """Layer width and profile: R_A against the run's cost relative to the same domain without
    a layer. A layer's cost is its particles (every particle costs the same per step), so the
    extra cost is its share of the particles; wall times of these 1D runs are dominated by fixed overheads."""
    study = ROOT / "docs" / "data" / "absorbing_study.json"
    if not study.exists():
        ax.set_title("layers: run examples/absorbing_study.py first")
        return
    table = json.loads(study.read_text())["1d_width_profile"]
    profiles = {}
    for key, r in table.items():
        profile, width = key.split(" | ")
        profiles.setdefault(profile, []).append((float(width.rstrip("w")), r))
    for profile, points in profiles.items():
        points.sort()
        ax.semilogy([100 * r["layer_share"] for _, r in points], [r["R_A"] for _, r in points],
                    "o-", label=profile)
        for width, r in points:
            ax.annotate(f"{width:g}w", (100 * r["layer_share"], r["R_A"]), fontsize=6)
    ax.legend(fontsize=7)
    ax.set(xlabel="extra cost over no layer [%] (the layer's share of the particles)", ylabel="R_A",
           title="absorbing layer (1D, 60 m domain): width and profile")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--outdir", type=pathlib.Path, default=DOCS,
                        help="where the figure, data and table go (default: docs/)")
    args = parser.parse_args()
    DOCS = args.outdir
    run(args.quick)
