"""Still water on disordered particle arrangements (docs/scheme.md, finding 12): a periodic
lake 0.727 m deep over the background depth 0.5 m, at rest but for a tiny random velocity,
on arrangements a lattice does not have. Prints max |v| over time for each case; a stable
scheme keeps it at or below its start.

    python bench/arrangement_stability.py                 # every case, about 3 minutes here
    python bench/arrangement_stability.py --cases pairs channel
    python bench/arrangement_stability.py --shifting 0      # without particle shifting

Cases: ``jitter`` (2D, 32 x 32 at dx = 0.05, moved at random by up to 0.1 / 0.2 / 0.3 dx),
``seeds`` (the same at 24 x 24 for six seeds), ``pairs`` (a lattice stretched 1.5x along x,
each particle split into two 0.3 / 0.45 dx apart), ``structured`` (offsets
0.6 dx (frac(0.919 k + phase) - 1/2), pairs 0.4 dx apart every twelfth particle),
``channel`` (the domain's particles of a 1.0 | 0.5 m bore through 4 m refilling layers at
16 s, put at rest at uniform depth), ``1d`` (200 particles at dx = 0.02, jitter 0.1 / 0.3 dx).
``--shifting`` sets particle shifting's coefficient (finding 13; default: the package's).
"""

from __future__ import annotations

import argparse

import numpy as np

import shallowsph as ss

DEPTH, BACKGROUND = 0.727, 0.5


#: Simulation options every case takes (``--shifting``).
OPTIONS: dict = {}


def lake(lo, hi, position, area, noise=1e-9, seed=0, **options) -> ss.Simulation:
    dim = len(lo)
    rng = np.random.default_rng(seed)
    sides = ("x-", "x+", "y-", "y+")[: 2 * dim]
    scene = ss.Scene.from_particles(lo, hi, position, depth=np.full(len(position), DEPTH),
                                    velocity=noise * rng.standard_normal(position.shape),
                                    area=area, boundaries={s: "periodic" for s in sides})
    return ss.Simulation(scene, background_depth=BACKGROUND, **OPTIONS, **options)


def history(name: str, sim: ss.Simulation, times) -> None:
    row = [f"start {np.abs(sim.particles()['velocity']).max():.1e}"]
    for t in times:
        try:
            sim.run(until=float(t))
        except ss.ShallowSphError as error:
            row.append(f"{type(error).__name__} at {sim.time:.1f} s")
            break
        row.append(f"{t:g} s {np.abs(sim.particles()['velocity']).max():.1e}")
    print(f"{name:44s} " + "  ".join(row), flush=True)


def jittered(dim: int, n: int, dx: float, jitter: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(*[np.arange(n)] * dim, indexing="ij"), -1).reshape(-1, dim)
    return (grid + 0.5 + rng.uniform(-jitter, jitter, grid.shape)) * dx


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", nargs="+",
                        default=["jitter", "seeds", "pairs", "structured", "channel", "1d"])
    parser.add_argument("--shifting", type=float, default=None,
                        help="particle shifting's coefficient (default: the package's)")
    args = parser.parse_args()
    if args.shifting is not None:
        OPTIONS["shifting"] = args.shifting
    if "jitter" in args.cases:
        for jitter in (0.1, 0.2, 0.3):
            p = jittered(2, 32, 0.05, jitter, 3)
            history(f"2D jitter {jitter} dx", lake((0, 0), (1.6, 1.6), p, 0.05**2, seed=3),
                    [2, 5, 10, 20, 40, 60])
    if "seeds" in args.cases:
        for seed in range(6):
            for jitter in (0.1, 0.2, 0.3):
                p = jittered(2, 24, 0.05, jitter, seed)
                history(f"2D jitter {jitter} dx, seed {seed}",
                        lake((0, 0), (1.2, 1.2), p, 0.05**2, seed=seed), [20])
    if "pairs" in args.cases:
        dy, dxx = 0.1, 0.15
        nx, ny = int(round(4.0 / dxx)), 10
        x, y = np.meshgrid((np.arange(nx) + 0.5) * dxx, (np.arange(ny) + 0.5) * dy, indexing="ij")
        base = np.column_stack([x.ravel(), y.ravel()])
        for apart in (0.3, 0.45):
            o = [0.5 * apart * dy, 0.0]
            p = np.vstack([base - o, base + o])
            p[:, 0] %= nx * dxx
            history(f"2D pairs {apart} dx apart", lake((0, 0), (nx * dxx, 1.0), p,
                    nx * dxx / len(p), noise=1e-10), [2, 4, 8])
    if "structured" in args.cases:
        n, dx = 24, 0.05
        k = np.arange(n * n)
        p = np.column_stack([(k % n + 0.5) * dx, (k // n + 0.5) * dx])
        for a in range(2):
            p[:, a] += 0.6 * dx * (((k * 7919 + a * 104_729) % 1000) / 1000.0 - 0.5)
        history("2D structured jitter", lake((0, 0), (1.2, 1.2), p % (n * dx), dx * dx),
                [2, 5, 10, 20, 40])
    if "channel" in args.cases:
        depth = lambda q: np.where(q[:, 0] < 0.0, 1.0, 0.5)  # noqa: E731
        layers = {"x-": ss.AbsorbingLayer(width=4.0), "x+": ss.AbsorbingLayer(width=4.0),
                  "y-": "periodic", "y+": "periodic"}
        bore = ss.Simulation(ss.Scene(lo=(-10.0, 0.0), hi=(10.0, 1.0), dx=0.1, depth=depth,
                                      boundaries=layers), **OPTIONS)
        bore.run(until=16.0)
        q = bore.particles()
        keep = (q["position"][:, 0] >= -8.0) & (q["position"][:, 0] < 4.0)
        history("2D channel's domain particles at 16 s", lake(
            (-8.0, 0.0), (4.0, 1.0), q["position"][keep],
            q["volume"][keep] / q["depth"][keep], noise=1e-10), [2, 4, 8, 12])
    if "1d" in args.cases:
        for jitter in (0.1, 0.3):
            p = jittered(1, 200, 0.02, jitter, 3)
            history(f"1D jitter {jitter} dx", lake((0.0,), (4.0,), p, 0.02, seed=3),
                    [2, 10, 40])


if __name__ == "__main__":
    main()
