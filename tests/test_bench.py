"""The benchmarks' own references stay true to the engine.

bench/riemann_limit.c is the tight C step BENCHMARKS.md measures the default scheme against;
it is only a reference while it does the engine's arithmetic. A change to the default scheme
that is not carried into it fails here, not silently in a benchmark table.
"""

import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc to build bench/riemann_limit.c")
def test_the_tight_c_step_is_the_engines_step():
    """1D and 2D scenes (walls, a bore-like bump that fires the sensor, growing h), 1 and 10
    steps: every field within 1e-10 of its scale (the check's round-off is ~2e-13)."""
    out = subprocess.run([sys.executable, str(ROOT / "bench" / "riemann_limit_check.py"),
                          "--steps", "1", "10"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "agrees" in out.stdout
