"""Absorbing layers: absorption, robustness, water budget and the API (issue 3)."""

import math
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import shallowsph as ss
from conftest import gaussian

C = math.sqrt(9.81)


def pulse_scene(layer, *, a=0.01, w=1.5, x0=None, length=60.0, dx=0.1, left="wall"):
    x0 = 0.75 * length if x0 is None else x0
    return ss.Scene(lo=(0.0,), hi=(length,), dx=dx, depth=1.0,
                    eta=lambda p: a * np.exp(-(((p[:, 0] - x0) / w) ** 2)),
                    boundaries={"x-": left, "x+": layer})


def test_issue_1d_acceptance():
    """H = 1, a = 0.01, w = 1.5 m, dx = 0.1, wall at x-, default layer 2w at x+: R_A <= 1 %."""
    r = ss.reflection(pulse_scene(ss.AbsorbingLayer(width=3.0)), until=40.0, every=0.2)
    # The continuum law gives exp(-20) = 2e-9 for the default; what is left is the discrete
    # floor of a layer 30 particles wide, well under the 1 % target.
    assert r.amplitude <= 0.01
    assert r.energy <= 1e-4
    assert r.wave_energy[-1] <= 1e-4


@pytest.mark.slow
def test_issue_2d_acceptance():
    """Radial pulse in a 16 m square, layers 2w on all four sides: residual after the wave
    left at most 0.5 % of the incident amplitude (issue 12; issue 3 asked for 3 %, which
    the split layer with a tangential share met at 2.07 %). Run on the quarter x, y >= 8 m
    with walls on the symmetry lines: a wall is a mirror in this solver (its particles'
    images), so the quarter is the square's symmetric solution, corners included, at a
    quarter of the cost (with the tangential share it measured 2.07 % / 2.24 % against the
    square's 2.16 % / 2.34 %, whose lattice spacing differs by 1 %)."""
    w = 1.5
    layer = ss.AbsorbingLayer(width=2 * w)
    scene = ss.Scene(lo=(8.0, 8.0), hi=(16.0, 16.0), dx=0.15, depth=1.0,
                     eta=gaussian((8.0, 8.0), w, 0.01),
                     boundaries={"x-": "wall", "y-": "wall", "x+": layer, "y+": layer})
    gone = (math.hypot(8.0, 8.0) + 2 * w) / C
    r = ss.reflection(scene, until=8.0, every=0.25, window=(gone, 8.0))
    assert r.amplitude <= 0.005
    # Residual relative to the incident amplitude at the boundary, also while the wave leaves.
    assert np.max(np.abs(r.eta - r.eta_reference)) / r.incident <= 0.005


@settings(max_examples=8)
@given(a=st.floats(0.001, 0.05), w=st.floats(0.8, 2.0), where=st.floats(0.3, 0.85),
       widths=st.floats(2.0, 4.0))
def test_default_layer_absorbs_random_pulses(a, w, where, widths):
    length = 40.0
    x0 = where * length
    layer = ss.AbsorbingLayer(width=widths * w)
    # Both halves have reached the layer, and the slower dispersive tail SPH leaves behind a
    # pulse only 8 dx wide has followed them (short waves travel below c).
    until = (x0 + length + 3 * w) / C + 8.0
    r = ss.reflection(pulse_scene(layer, a=a, w=w, x0=x0, length=length), until=until, every=0.25)
    assert r.amplitude <= 0.01
    assert r.wave_energy[-1] <= 1e-4


@settings(max_examples=8)
@given(sigma=st.floats(1.0, 1e8), profile=st.sampled_from(["polynomial", "constant"]),
       order=st.floats(0.0, 4.0), dim=st.sampled_from([1, 2]))
def test_huge_sigma_stays_finite_and_positive(sigma, profile, order, dim):
    layer = ss.AbsorbingLayer(width=0.6, profile=profile, order=order, sigma_max=sigma)
    sides = ["x-", "x+", "y-", "y+"][: 2 * dim]
    scene = ss.Scene(lo=(0.0,) * dim, hi=(4.0,) * dim, dx=0.1, depth=1.0,
                     eta=gaussian((2.0,) * dim, 0.5, 0.1), boundaries={s: layer for s in sides})
    sim = ss.Simulation(scene)
    dt0 = sim.next_dt
    sim.run(until=2.0)
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)
    assert np.all(np.isfinite(p["velocity"]))
    # The sink is integrated exactly: it never shrinks the time step.
    assert sim.steps <= 2.0 / dt0 * 1.5


@pytest.mark.parametrize("profile", ["hyperbolic", "shifted_hyperbolic"])
def test_singular_profiles_are_safe(profile):
    layer = ss.AbsorbingLayer(width=1.0, profile=profile)
    sim = ss.Simulation(pulse_scene(layer, length=10.0, w=0.8, a=0.05))
    sim.run(until=5.0)
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)


@given(dim=st.sampled_from([1, 2]), a=st.floats(-0.1, 0.1), split=st.booleans(),
       formulation=st.sampled_from(["continuity", "summation"]))
def test_water_budget_closes_and_nothing_leaks(dim, a, split, formulation):
    if formulation == "summation":
        split = False
    layer = ss.AbsorbingLayer(width=0.5, split=split)
    sides = ["x-", "x+", "y-", "y+"][: 2 * dim]
    scene = ss.Scene(lo=(0.0,) * dim, hi=(3.0,) * dim, dx=0.1, depth=1.0,
                     eta=gaussian((1.0,) * dim, 0.4, a), boundaries={s: layer for s in sides})
    sim = ss.Simulation(scene, formulation=formulation)
    d0 = sim.diagnostics()
    sim.run(until=1.5)
    d = sim.diagnostics()
    total0 = d0["volume"] + d0["volume_layers"]
    # Volumes are sums of O(N) terms: round-off ~ N eps relative.
    tol = 1e-12 * total0
    assert abs(d["volume"] - (d0["volume"] + d["volume_exchanged"])) <= tol
    assert abs(d["volume"] + d["volume_layers"] - (total0 + d["volume_sink"])) <= tol
    x = sim.particles()["position"]
    assert np.all(x >= np.array(scene.box_lo)) and np.all(x <= np.array(scene.box_hi))
    assert len(x) == scene.n_particles


def test_continuum_law_holds_for_weak_layers():
    """R = exp(-2/c int sigma): with sigma_max = k c / L (linear) R = exp(-k)."""
    for k in (1.0, 3.0):
        layer = ss.AbsorbingLayer(width=3.0, profile="polynomial", order=1, sigma_max=k * C / 3.0)
        r = ss.reflection(pulse_scene(layer, a=0.001), until=25.0, every=0.2, viscosity="none")
        # Far above the discrete floor the SPH layer is the continuum layer, to a few percent
        # (the pulse is resolved by 15 particles per width).
        assert r.amplitude == pytest.approx(math.exp(-k), rel=0.05)


@pytest.mark.parametrize("damp", ["velocity", "depth"])
def test_one_sided_damping_reflects(damp):
    """Damping only one field is not matched (the sink couples the characteristic variables
    v +- (g/c) eta) and reflects tens of percent; docs/absorbing-layers.md measures 73-74 %."""
    layer = ss.AbsorbingLayer(width=3.0, damp=damp)
    r = ss.reflection(pulse_scene(layer), until=25.0, every=0.2)
    assert r.amplitude >= 0.2


@pytest.mark.slow
def test_split_layer_beats_sponge_in_2d_corners():
    w = 1.0
    scenes = {}
    for split in (True, False):
        layer = ss.AbsorbingLayer(width=2 * w, split=split)
        scenes[split] = ss.Scene(lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.2, depth=1.0,
                                 eta=gaussian((3.0, 3.0), w, 0.01),
                                 boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})
    r = {k: ss.reflection(s, until=5.0, every=0.25) for k, s in scenes.items()}
    assert r[True].amplitude < 0.5 * r[False].amplitude


def test_layer_api():
    layer = ss.AbsorbingLayer(width=1.0)
    scene = pulse_scene(layer, length=10.0, w=0.8)
    assert scene.box_hi[0] == pytest.approx(11.0)
    assert scene.n_particles == 110
    sim = ss.Simulation(scene)
    p = sim.particles()
    assert p["in_layer"].sum() == 10
    assert np.all(p["position"][p["in_layer"], 0] > 10.0)
    assert np.isnan(sim.depth_at([[10.5]]))[0]
    assert sim.depth_at([[10.5]], include_layers=True)[0] == pytest.approx(1.0)
    # The thinnest layer allowed, three particles.
    thin = ss.Simulation(pulse_scene(ss.AbsorbingLayer(width=0.3), length=10.0, w=0.8))
    thin.run(until=3.0)
    assert np.all(thin.particles()["depth"] > 0)


@pytest.mark.parametrize(
    "make, word",
    [
        (lambda: ss.AbsorbingLayer(width=0.0), "width"),
        (lambda: ss.AbsorbingLayer(width=1.0, profile="cosine"), "profile"),
        (lambda: ss.AbsorbingLayer(width=1.0, damp="all"), "damp"),
        (lambda: ss.AbsorbingLayer(width=1.0, sigma_max=-1.0), "sigma_max"),
        (lambda: ss.Scene(lo=(0.0, 0.0), hi=(2.0, 2.0), dx=0.1,
                          boundaries={"x-": ss.AbsorbingLayer(1.0), "x+": "periodic"}), "periodic"),
        (lambda: ss.Simulation(pulse_scene(ss.AbsorbingLayer(1.0, velocity_out=(0.5,)), length=10.0)),
         "velocity_out"),
    ],
)
def test_bad_layers_are_refused(make, word):
    with pytest.raises(ValueError, match=word):
        make()


def test_tangential_outer_current_is_kept():
    layer = ss.AbsorbingLayer(width=0.5, velocity_out=(0.0, 0.3))
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3.0, 3.0), dx=0.1, depth=1.0,
                     velocity=lambda p: np.tile([0.0, 0.3], (len(p), 1)),
                     boundaries={"x-": layer, "x+": layer, "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    sim.run(until=1.0)
    v = sim.particles()["velocity"]
    assert np.allclose(v[:, 1], 0.3, atol=1e-6) and np.allclose(v[:, 0], 0.0, atol=1e-6)


@pytest.mark.slow
def test_layers_stay_quiet_over_long_2d_runs():
    """Long run, 2D: after a pulse has left a box closed by layers on all sides, the wave
    energy left in it only decays (bench/layer_long_run.py: 6.0e-7 of the pulse's at 50 s,
    3.5e-8 at 200 s, 9.1e-9 at 400 s). Berenger's split layer without the lattice filter
    (`filter=0`) grew it 27-fold between 40 and 200 s on this scene (past the pulse's own
    energy by 400 s): on the lattice the shortest waves travel backwards, which a matched
    layer amplifies; so did an unsplit PML (docs/absorbing-layers.md)."""
    layer = ss.AbsorbingLayer(2.0)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(8.0, 8.0), dx=0.25, depth=1.0,
                     eta=gaussian((5.6, 5.6), 1.0, 0.01),
                     boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene)
    e0 = sim.diagnostics()["wave_energy"]
    sim.run(until=50.0)
    early = sim.diagnostics()["wave_energy"]
    assert early <= 1e-4 * e0  # the pulse has left
    sim.run(until=200.0)
    assert sim.diagnostics()["wave_energy"] <= early


def _resumes_bitwise(scene, tmp_path):
    """Runs ``scene`` to 1 s straight and through a checkpoint at 0.5 s, asserts the two end
    the same bitwise, and returns the straight run and the checkpoint's path."""
    straight = ss.Simulation(scene)
    straight.run(until=0.5)  # the resumed run lands on 0.5 too
    straight.run(until=1.0)
    first = ss.Simulation(scene)
    path = tmp_path / "run.ckpt"
    first.run(until=0.5, checkpoint=path, checkpoint_steps=10 ** 9, checkpoint_seconds=1e-9)
    resumed = ss.Simulation.load(path)
    resumed.run(until=1.0)
    for key in ("position", "velocity", "depth"):
        assert np.array_equal(straight.particles()[key], resumed.particles()[key]), key
    return straight, path


def test_the_lattice_filter_is_a_layer_setting_kept_by_scene_files_and_checkpoints(tmp_path):
    """`filter` is the scene's (all layers share it), written to and read from scene files,
    and a run with a non-default filter resumes from its checkpoint bitwise; a negative
    share is refused with the parameter's name."""
    layer = ss.AbsorbingLayer(1.0, filter=0.5)
    bump = ss.shape("gaussian", center=[1.0, 1.5], width=0.4, amplitude=0.01)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(3.0, 3.0), dx=0.1, depth=1.0, eta=bump,
                     boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})
    again = ss.Scene.from_toml(scene.to_toml())
    assert again.layers["x+"].filter == 0.5
    straight, path = _resumes_bitwise(scene, tmp_path)
    # The filter acts: the same run without it differs.
    plain = ss.Simulation(ss.Scene(lo=(0.0, 0.0), hi=(3.0, 3.0), dx=0.1, depth=1.0, eta=bump,
                                   boundaries={s: ss.AbsorbingLayer(1.0, filter=0.0)
                                               for s in ("x-", "x+", "y-", "y+")}))
    plain.run(until=1.0)
    assert not np.array_equal(plain.particles()["depth"], straight.particles()["depth"])
    with pytest.raises(ValueError, match="filter"):
        ss.AbsorbingLayer(1.0, filter=-0.1)
    with pytest.raises(ValueError, match="filter"):
        ss.Scene(lo=(0.0,), hi=(3.0,), dx=0.1, depth=1.0,
                 boundaries={"x-": ss.AbsorbingLayer(1.0, filter=0.1),
                             "x+": ss.AbsorbingLayer(1.0)})


def test_the_drift_sink_is_a_layer_setting_kept_by_scene_files_and_checkpoints(tmp_path):
    """`drift` and `drift_time` are the scene's (all layers share them), written to and read
    from scene files; a 2D run with them resumes from its checkpoint bitwise (the sink's
    memory is saved), and one saved before the sink existed (no memory) still resumes; bad
    values are refused with the parameter's name."""
    layer = ss.AbsorbingLayer(1.0, drift=0.5, drift_time=3.0)
    bump = ss.shape("gaussian", center=[1.0, 1.5], width=0.4, amplitude=0.01)

    def scene(layer):
        return ss.Scene(lo=(0.0, 0.0), hi=(3.0, 3.0), dx=0.1, depth=1.0, eta=bump,
                        boundaries={s: layer for s in ("x-", "x+", "y-", "y+")})

    again = ss.Scene.from_toml(scene(layer).to_toml())
    assert (again.layers["x+"].drift, again.layers["x+"].drift_time) == (0.5, 3.0)
    straight, path = _resumes_bitwise(scene(layer), tmp_path)
    # The sink acts: the same run without it differs.
    plain = ss.Simulation(scene(ss.AbsorbingLayer(1.0, drift=0.0)))
    plain.run(until=1.0)
    assert not np.array_equal(plain.particles()["velocity"], straight.particles()["velocity"])
    # A checkpoint without the sink's memory (as written before it) resumes from zero memory.
    older = tmp_path / "older.ckpt"
    with zipfile.ZipFile(path) as source, zipfile.ZipFile(older, "w") as target:
        names = [i.filename for i in source.infolist()]
        assert "drift.npy" in names
        for name in names:
            if name != "drift.npy":
                target.writestr(name, source.read(name))
    old = ss.Simulation.load(older)
    old.run(until=1.0)
    assert np.all(np.isfinite(old.particles()["velocity"]))
    assert not np.array_equal(old.particles()["velocity"], straight.particles()["velocity"])
    for bad in (dict(drift=-0.1), dict(drift_time=0.0)):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ss.AbsorbingLayer(1.0, **bad)
    with pytest.raises(ValueError, match="drift"):
        ss.Scene(lo=(0.0,), hi=(3.0,), dx=0.1, depth=1.0,
                 boundaries={"x-": ss.AbsorbingLayer(1.0, drift=0.2),
                             "x+": ss.AbsorbingLayer(1.0)})
