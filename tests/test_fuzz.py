"""Fuzzing (issue 5): whatever the arguments or the scene file, only the package's documented
exceptions come out (ValueError, TypeError, ShallowSphError) - never a crash or a hang."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import shallowsph as ss

DOCUMENTED = (ValueError, TypeError, ss.ShallowSphError)

anything = st.one_of(
    st.none(), st.booleans(), st.integers(-10, 10**6), st.text(max_size=8),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3),
    st.tuples(st.floats(-10, 10), st.floats(-10, 10)),
)
numbers = st.one_of(st.floats(-1e3, 1e3), st.floats(allow_nan=True, allow_infinity=True),
                    st.integers(-5, 50))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    lo=st.one_of(anything, st.lists(numbers, min_size=1, max_size=3)),
    hi=st.one_of(anything, st.lists(numbers, min_size=1, max_size=3)),
    dx=st.one_of(anything, st.floats(0.05, 2.0)),
    depth=st.one_of(anything, st.floats(-1, 5)),
    boundaries=st.one_of(anything, st.dictionaries(
        st.sampled_from(["x-", "x+", "y-", "y+", "z+", ""]),
        st.one_of(st.sampled_from(["wall", "periodic", "open"]), anything,
                  st.builds(lambda w: ss.AbsorbingLayer(w), st.floats(0.3, 2.0))),
        max_size=4)),
    options=st.dictionaries(
        st.sampled_from(["kernel", "smoothing", "cfl", "threads", "formulation", "pressure",
                         "viscosity", "alpha", "switch", "alpha_min", "alpha_max", "precision",
                         "preset"]),
        st.one_of(anything, st.sampled_from(["wendland_c4", "continuity", "float32", "fast"])),
        max_size=3),
)
def test_scene_and_simulation_arguments(lo, hi, dx, depth, boundaries, options):
    try:
        scene = ss.Scene(lo=lo, hi=hi, dx=dx, depth=depth, boundaries=boundaries,
                         eta=lambda p: 0.01 * np.ones(len(p)))
        if scene.n_particles > 20_000:
            return
        sim = ss.Simulation(scene, **options)
        sim.run(until=0.05)
        p = sim.particles()
        assert np.all(np.isfinite(p["depth"]))
    except DOCUMENTED:
        pass


toml_values = st.one_of(
    st.integers(-3, 100), st.floats(-10, 100, allow_nan=False), st.booleans(),
    st.text(alphabet="abcdefgxyz_+-", max_size=10),
    st.lists(st.floats(-5, 50, allow_nan=False), max_size=3),
)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, list):
        return "[" + ", ".join(repr(float(x)) for x in v) + "]"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan"
    return repr(v)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    scene=st.dictionaries(st.sampled_from(["lo", "hi", "dx", "depth", "gravity", "corners", "bogus"]),
                          toml_values, max_size=6),
    simulation=st.dictionaries(st.sampled_from(["kernel", "smoothing", "cfl", "precision", "nope"]),
                               toml_values, max_size=3),
    garbage=st.sampled_from(["", "[[", "x = ", "[scene]\n[scene]", "\x00", "[scene.eta]\nshape = 3"]),
)
def test_scene_files(scene, simulation, garbage):
    text = "[scene]\n" + "".join(f"{k} = {_toml_value(v)}\n" for k, v in scene.items())
    text += "[simulation]\n" + "".join(f"{k} = {_toml_value(v)}\n" for k, v in simulation.items())
    for source in (text, text + garbage):
        try:
            s = ss.Scene.from_toml(source)
            if s.n_particles <= 20_000:
                ss.Simulation(s).run(until=0.02)
        except DOCUMENTED:
            pass
