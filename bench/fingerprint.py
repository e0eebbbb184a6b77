"""Bitwise fingerprints of a set of reference runs, to show that a refactor changed nothing.

    python bench/fingerprint.py > before.txt     # on the old tree
    python bench/fingerprint.py > after.txt      # on the new tree
    diff before.txt after.txt                    # empty: every state is bitwise the same

Each line is a scene, its step count and a SHA-256 over every particle array and the clock
after the run. The scenes cover the default 1D and 2D runs, the older formulations
(continuity, summation), fixed h, float32, a dam break and a periodic 2D box.
``--ignore KEY`` leaves a particle array out (for a change that means to alter that one
array only).
"""

from __future__ import annotations

import hashlib

import numpy as np

import shallowsph as ss


def _gauss(center, width=1.0, amplitude=0.01):
    c = np.asarray(center, dtype=float)
    return lambda p: amplitude * np.exp(-np.sum((p - c) ** 2, axis=1) / width**2)


def cases():
    yield "pulse_1d_walls", ss.Scene(lo=(0.0,), hi=(30.0,), dx=0.1, eta=_gauss([20.0])), {}, 3.0
    yield "pulse_1d_layers", ss.Scene(
        lo=(0.0,), hi=(30.0,), dx=0.1, eta=_gauss([20.0]),
        boundaries={"x-": "wall", "x+": ss.AbsorbingLayer(width=3.0)}), {}, 6.0
    yield "pulse_1d_fixed", ss.Scene(lo=(0.0,), hi=(30.0,), dx=0.1, eta=_gauss([20.0])), \
        dict(smoothing_length="fixed"), 3.0
    yield "pulse_1d_f32", ss.Scene(lo=(0.0,), hi=(30.0,), dx=0.1, eta=_gauss([20.0], amplitude=0.05)), \
        dict(precision="float32"), 3.0
    yield "dam_1d", ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.05,
                             depth=lambda p: np.where(p[:, 0] < 10.0, 1.0, 0.5)), {}, 1.0
    yield "pulse_2d_walls", ss.Scene(lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.2, eta=_gauss([4.0, 4.0])), {}, 1.5
    yield "pulse_2d_layers", ss.Scene(
        lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.2, eta=_gauss([4.0, 4.0]),
        boundaries={s: ss.AbsorbingLayer(width=1.0) for s in ("x-", "x+", "y-", "y+")}), {}, 1.5
    yield "pulse_2d_periodic", ss.Scene(
        lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.2, eta=_gauss([4.0, 4.0]),
        velocity=lambda p: np.column_stack([0.1 + 0 * p[:, 0], 0.05 + 0 * p[:, 0]]),
        boundaries={s: "periodic" for s in ("x-", "x+", "y-", "y+")}), {}, 1.5
    for formulation in ("continuity", "summation"):
        yield f"pulse_1d_{formulation}", ss.Scene(
            lo=(0.0,), hi=(30.0,), dx=0.1, eta=_gauss([20.0]),
            boundaries={"x-": "wall", "x+": ss.AbsorbingLayer(width=3.0, split=False)}), \
            dict(formulation=formulation), 6.0
        yield f"pulse_2d_{formulation}", ss.Scene(
            lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.2, eta=_gauss([4.0, 4.0])), \
            dict(formulation=formulation), 1.5


def fingerprint(sim, ignore=()) -> str:
    digest = hashlib.sha256()
    parts = sim.particles()
    for key in sorted(set(parts) - set(ignore)):
        digest.update(key.encode())
        digest.update(np.ascontiguousarray(parts[key]).tobytes())
    digest.update(np.float64(sim.time).tobytes())
    return digest.hexdigest()[:20]


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ignore", action="append", default=[], metavar="KEY",
                        help="a particle array to leave out (repeatable)")
    args = parser.parse_args()
    for name, scene, options, until in cases():
        sim = ss.Simulation(scene, threads=2, **options)
        sim.run(until=until)
        print(f"{name:20s} steps={sim.steps:6d} {fingerprint(sim, args.ignore)}")


if __name__ == "__main__":
    main()
