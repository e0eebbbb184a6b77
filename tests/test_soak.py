"""Soak (issue 5): a million steps of a 1D scene. Volume conserved, state finite, memory flat."""

import os

import numpy as np
import pytest

import shallowsph as ss
from conftest import gaussian


def resident_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs Linux /proc")
def test_a_million_steps():
    scene = ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.1, depth=1.0, eta=gaussian((2.0,), 0.5, 0.05),
                     boundaries={"x-": "periodic", "x+": "periodic"})
    sim = ss.Simulation(scene, threads=1)
    volume = sim.diagnostics()["volume"]
    # Warm up allocations, then measure memory over the remaining steps.
    sim.run(steps=100_000)
    before = resident_bytes()
    sim.run(steps=900_000)
    after = resident_bytes()
    assert sim.steps >= 1_000_000
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)
    assert np.all(np.isfinite(p["velocity"]))
    # The particles carry fixed volumes: the total is the same sum of the same numbers.
    assert sim.diagnostics()["volume"] == volume
    # Flat memory: nothing grows per step (allow 4 MiB of allocator noise).
    assert after - before <= 4 * 2**20
