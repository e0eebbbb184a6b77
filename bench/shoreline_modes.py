"""Linear stability of a 2D lake at rest around an island: the eigenvalues of one step.

Runs ``rust/bench/examples/step_map.rs`` (the Jacobian of one leapfrog step of the default
scheme about the lake at rest of tests/test_coast.py's island, by central differences on a
checkpoint: state x, v, depth and the stored acceleration of every particle), then prints the
largest eigenvalues of the step, their growth rate ln|lambda| / dt and where their modes live.
With ``--seed`` it also runs the lake from rest plus 1e-9 times the leading mode.

    python bench/shoreline_modes.py                       # dx 0.15, cfl 0.3
    python bench/shoreline_modes.py --dx 0.2 --cfl 0.15 --seed

Measured (docs/coast.md, "The 2D island"): at dx 0.2, 0.15 and 0.12 the step has a real
eigenvalue above 1 at every cfl (0.50, 0.69, 0.26 /s), in a mode of the shallowest ring of
particles drifting up the beach while their depth falls: a static instability of the
semi-discrete scheme, not a time-step limit.
"""

import argparse
import pathlib
import subprocess
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def step_map(dx, cfl, out, seed=None, amplitude=1e-9):
    command = ["cargo", "run", "--quiet", "--release", "-p", "shallowsph-bench",
               "--example", "step_map", "--", str(dx), str(cfl), str(out)]
    if seed is not None:
        command += [str(seed), str(amplitude)]
    return subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.15)
    parser.add_argument("--cfl", type=float, default=0.3)
    parser.add_argument("--modes", type=int, default=4)
    parser.add_argument("--seed", action="store_true", help="run from the leading mode")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "jacobian"
        step_map(args.dx, args.cfl, out)
        meta = np.loadtxt(f"{out}.txt")
        count, dt = len(meta), meta[0, 4]
        jac = np.fromfile(f"{out}.bin").reshape(7 * count, 7 * count)
        values, vectors = np.linalg.eig(jac)
        order = np.argsort(-np.abs(values))
        centre = meta[:, :2] - 1.5
        radius = np.hypot(centre[:, 0], centre[:, 1])
        print(f"dx = {args.dx} m, cfl = {args.cfl}: {count} particles, dt = {dt:.4g} s")
        for k in order[: args.modes]:
            mode = np.abs(vectors[:, k]).reshape(count, 7)
            top = np.argsort(-mode[:, :2].max(axis=1))[:4]
            print(f"  lambda = {values[k]:.5f}  growth {np.log(abs(values[k])) / dt:+.3f} /s  "
                  f"at r = {np.round(radius[top], 3)} m, depth {np.round(meta[top, 2], 4)} m")
        if args.seed:
            mode = np.real(vectors[:, order[0]])
            mode /= np.abs(mode).max()
            seed = pathlib.Path(tmp) / "mode.bin"
            mode.astype("<f8").tofile(seed)
            print("  steps, time [s], max |v| [m/s] from rest + 1e-9 x the leading mode:")
            print("   " + step_map(args.dx, args.cfl, out, seed).replace("\n", "\n   "))


if __name__ == "__main__":
    main()
