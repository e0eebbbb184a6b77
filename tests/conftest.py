"""Shared helpers for the test suite."""

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import shallowsph as ss

# Each example runs a (small) simulation: few examples, no deadline (wall time is not a test).
settings.register_profile(
    "ci", max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("ci")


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
