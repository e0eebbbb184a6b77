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


@st.composite
def valid_runs(draw):
    """A valid scene and valid options, drawn across the whole option space, so that the fuzz
    reaches the time stepping (the tests above are mostly refused up front)."""
    dim = draw(st.sampled_from([1, 2]))
    dx = draw(st.sampled_from([0.05, 0.1, 0.25]))
    n = draw(st.integers(12, 80) if dim == 1 else st.integers(8, 24))
    length = n * dx
    depth = draw(st.floats(0.01, 5.0))
    amplitude = draw(st.floats(-0.5, 0.9)) * depth
    width = draw(st.floats(2 * dx, max(2 * dx, 0.3 * length)))
    sides = ["x-", "x+", "y-", "y+"][: 2 * dim]
    kinds = {}
    for axis in range(dim):
        kind = draw(st.sampled_from(["wall", "periodic", "layer"]))
        lo_side, hi_side = sides[2 * axis], sides[2 * axis + 1]
        if kind == "periodic":
            kinds[lo_side] = kinds[hi_side] = "periodic"
        else:
            kinds[lo_side] = "wall"
            kinds[hi_side] = (ss.AbsorbingLayer(width=draw(st.floats(3 * dx, 2.0)),
                                                profile=draw(st.sampled_from(
                                                    ["polynomial", "constant", "hyperbolic",
                                                     "shifted_hyperbolic"])))
                              if kind == "layer" else "wall")
    centre = [0.5 * length] * dim
    scene = ss.Scene(lo=(0.0,) * dim, hi=(length,) * dim, dx=dx, depth=depth, boundaries=kinds,
                     eta=lambda p: amplitude * np.exp(-np.sum((p - centre) ** 2, axis=1) / width**2))
    options = dict(
        kernel=draw(st.sampled_from(["wendland_c2", "cubic_spline", "wendland_c4"])),
        smoothing=draw(st.floats(0.8, 2.5)),
        cfl=draw(st.floats(0.05, 1.0)),
        viscosity=draw(st.sampled_from(["monaghan", "lax_friedrichs", "none"])),
        switch=draw(st.sampled_from(["morris_monaghan", None])),
        precision=draw(st.sampled_from(["float64", "float32"])),
        threads=draw(st.sampled_from([1, 2])),
    )
    if scene.layers:
        options["formulation"] = "continuity"
    else:
        options.update(draw(st.sampled_from([
            dict(formulation="summation"),
            dict(formulation="summation", smoothing_length="fixed", pressure="symmetric"),
            dict(formulation="summation", smoothing_length="fixed", pressure="difference"),
            dict(formulation="continuity", pressure="symmetric"),
            dict(formulation="continuity", pressure="difference"),
        ])))
    return scene, options, 20 * dx / math.sqrt(9.81 * depth)


#: Wall seconds one drawn run may take (they take well under one): a run that makes no
#: progress fails here, or at the suite's per-test timeout, instead of passing late.
RUN_SECONDS = 30.0


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(run=valid_runs())
def test_valid_runs_end_finite_or_diverge_cleanly(run):
    """Every valid run ends with a finite state and positive depths within a time bound, or
    raises SimulationDiverged, with its reason, and the last good state (finite, positive)
    in place."""
    import time

    scene, options, until = run
    try:
        sim = ss.Simulation(scene, **options)
    except ValueError as refused:
        # Some draws cannot work (a periodic box shorter than two supports once h has grown,
        # a kernel too narrow for its lattice): refused up front, naming the argument.
        assert "`" in str(refused)
        return
    start = time.monotonic()
    try:
        sim.run(until=until)
        assert sim.time == until
    except ss.SimulationDiverged as diverged:
        assert sim.time < until
        # A divergence passes only with its reason: the step, the time, the particle and
        # the quantity that went wrong.
        message = str(diverged)
        assert "step" in message and "t = " in message and "particle" in message, message
    assert time.monotonic() - start < RUN_SECONDS
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)
    assert np.all(np.isfinite(p["position"])) and np.all(np.isfinite(p["velocity"]))
