"""Shared helpers for the test suite."""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import shallowsph as ss

# Each example runs a (small) simulation: few examples, no deadline (wall time is not a test).
settings.register_profile(
    "ci", max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("ci")


def pytest_configure(config):
    """Give each xdist worker a core of its own.

    A simulation starts one thread per core it may run on. With one worker per core, two
    workers' pools would put two threads on each core, and a rayon thread that waits for work
    spins: pinned, each worker's pool has one thread and the suite's runs do not contend.
    """
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")
    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "0"))
    if not worker.startswith("gw") or not hasattr(os, "sched_setaffinity"):
        return
    cores = sorted(os.sched_getaffinity(0))
    if workers == len(cores) > 1:
        os.sched_setaffinity(0, {cores[int(worker[2:]) % len(cores)]})


def pytest_collection_modifyitems(config, items):
    """Run the long physics checks (marked ``slow``) first, in their order, then the rest.

    xdist's workers steal pending tests from each other, not running ones: a long test that
    starts last keeps its worker busy while the other has nothing left to take. Started
    first, the long tests are spread over both workers and the many short ones fill the end.
    """
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


def gaussian(center, width, amplitude):
    """eta(p) = amplitude exp(-|p - center|^2 / width^2) for p of shape (N, dim)."""
    center = np.asarray(center, dtype=float)

    def eta(p):
        return amplitude * np.exp(-np.sum((p - center) ** 2, axis=1) / width**2)

    return eta


@pytest.fixture
def pulse_1d():
    """A small 1D scene with a Gaussian hump between walls."""
    return ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.1, depth=1.0, eta=gaussian((10.0,), 1.0, 0.01))
