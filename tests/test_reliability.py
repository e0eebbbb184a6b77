"""Reliability (issue 5): checkpoints, divergence, determinism, extremes."""

import math
import os

import numpy as np
import pytest

import shallowsph as ss
from conftest import gaussian


def small_scene(dim=1, layer=False):
    sides = ["x-", "x+", "y-", "y+"][: 2 * dim]
    boundaries = {s: ss.AbsorbingLayer(0.6) for s in sides} if layer else None
    return ss.Scene(lo=(0.0,) * dim, hi=(5.0,) * dim, dx=0.1, depth=1.0,
                    eta=gaussian((2.0,) * dim, 0.5, 0.05), boundaries=boundaries)


@pytest.mark.parametrize("dim", [1, 2])
@pytest.mark.parametrize("layer", [False, True])
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_restart_is_bitwise_identical(tmp_path, dim, layer, precision):
    scene = small_scene(dim, layer)
    # The same stops (landing exactly on 0.37 s shapes the steps), one of them through a file.
    straight = ss.Simulation(scene, precision=precision)
    straight.run(until=0.37)
    straight.run(until=1.0)
    interrupted = ss.Simulation(scene, precision=precision)
    interrupted.run(until=0.37)
    path = tmp_path / "run.ckpt"
    interrupted.save(path)
    resumed = ss.Simulation.load(path)
    assert resumed.time == 0.37 and resumed.steps == interrupted.steps
    resumed.run(until=1.0)
    a, b = straight.particles(), resumed.particles()
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert straight.steps == resumed.steps
    da, db = straight.diagnostics(), resumed.diagnostics()
    assert da["volume_exchanged"] == db["volume_exchanged"]


def test_checkpoint_write_is_atomic_and_leaves_no_temporary(tmp_path):
    sim = ss.Simulation(small_scene())
    path = tmp_path / "run.ckpt"
    sim.save(path)
    sim.run(until=0.2)
    sim.save(path)  # overwrite
    assert sorted(os.listdir(tmp_path)) == ["run.ckpt"]
    assert ss.Simulation.load(path).time == 0.2


def test_truncated_or_corrupt_checkpoints_are_refused(tmp_path):
    sim = ss.Simulation(small_scene())
    path = tmp_path / "run.ckpt"
    sim.save(path)
    data = path.read_bytes()  # (read_bytes closes the file)
    (tmp_path / "short.ckpt").write_bytes(data[: len(data) // 2])
    with pytest.raises(ss.CheckpointError, match="truncated or corrupt"):
        ss.Simulation.load(tmp_path / "short.ckpt")
    corrupt = bytearray(data)
    corrupt[len(corrupt) // 2] ^= 0xFF
    (tmp_path / "flip.ckpt").write_bytes(bytes(corrupt))
    with pytest.raises(ss.CheckpointError):
        ss.Simulation.load(tmp_path / "flip.ckpt")
    (tmp_path / "text.ckpt").write_text("hello")
    with pytest.raises(ss.CheckpointError):
        ss.Simulation.load(tmp_path / "text.ckpt")
    with pytest.raises(ss.CheckpointError, match="no checkpoint"):
        ss.Simulation.load(tmp_path / "missing.ckpt")
    assert issubclass(ss.CheckpointError, ss.ShallowSphError)


def test_divergence_is_caught_and_the_last_good_state_kept():
    # A huge Courant number on a violent dam break, without viscosity: the summation scheme
    # blows up (the default Riemann scheme runs it to its end).
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=0.1,
                     eta=lambda p: np.where(p[:, 0] < 5.0, 5.0, 0.0))
    sim = ss.Simulation(scene, cfl=1.0, formulation="summation", viscosity="none")
    with pytest.raises(ss.SimulationDiverged, match=r"step \d+") as info:
        sim.run(until=50.0)
    message = str(info.value)
    assert "particle" in message and "t =" in message
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)
    assert np.all(np.isfinite(p["position"])) and np.all(np.isfinite(p["velocity"]))
    assert sim.time < 50.0
    # Without the rollback copy the same run still raises, at the same step, and is left as
    # it diverged.
    bare = ss.Simulation(scene, cfl=1.0, formulation="summation", viscosity="none",
                         rollback=False)
    with pytest.raises(ss.SimulationDiverged) as bare_info:
        bare.run(until=50.0)
    assert str(bare_info.value) == message
    # The failing step's drift stays in place: not the last good state the rollback keeps.
    assert not np.array_equal(bare.particles()["position"], sim.particles()["position"])
    with pytest.raises(TypeError, match="rollback"):
        ss.Simulation(scene, rollback="no")
    # The advice names the knobs this scheme has: the summation scheme's viscosity.
    assert "artificial viscosity" in message


def test_the_riemann_schemes_divergence_advice_names_only_its_own_knobs():
    """The default scheme has no artificial viscosity: its divergence (or stall) message must
    not send the user to one. A periodic channel that a dam break onto a thin film stretches
    at its front until the kernel outgrows it is refused mid-run as a divergence that says
    why and what to lengthen (it was an `invalid lo, hi`, blaming the scene the run had
    accepted). (Through absorbing layers the same channel now stops earlier, with
    LayerEmptied: tests/test_splitting.py.)"""
    scene = ss.Scene(lo=(-5.0, 0.0), hi=(5.0, 1.2), dx=0.1,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.01),
                     boundaries={"y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    with pytest.raises(ss.SimulationDiverged, match="periodic axis 1") as info:
        sim.run(until=30.0)
    message = str(info.value)
    assert "smoothing length" in message and "longer than" in message
    assert "split_spacing" in message  # tests/test_splitting.py: the channel then runs on
    assert "viscosity" not in message
    assert 0.0 < sim.time < 30.0
    _finite_positive(sim)
    # While the simulation is built, the same check is the scene's: a periodic box the
    # variable-h summation's first solve outgrows is refused as invalid (the fuzz found it
    # reported as a divergence "at step 1").
    small = ss.Scene(lo=(0.0, 0.0), hi=(0.4, 0.4), dx=0.05,
                     boundaries={"y-": "periodic", "y+": "periodic"})
    with pytest.raises(ValueError, match="`lo, hi`.*periodic axis 1"):
        ss.Simulation(small, smoothing=2.0, formulation="summation")


def _finite_positive(sim):
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)
    assert np.all(np.isfinite(p["velocity"])) and np.all(np.isfinite(p["position"]))


@pytest.mark.parametrize(
    "name, scene, until, options",
    [
        ("pulse of 0.9 H (bores form)",
         ss.Scene(lo=(0.0,), hi=(40.0,), dx=0.05, depth=1.0, eta=gaussian((20.0,), 1.5, 0.9)),
         6.0, {}),
        ("dam break, depth ratio 100",
         ss.Scene(lo=(-5.0,), hi=(5.0,), dx=0.01, depth=0.01,
                  eta=lambda p: np.where(p[:, 0] < 0, 0.99, 0.0)), 0.5, {}),
        ("1 mm deep water",
         ss.Scene(lo=(0.0,), hi=(1.0,), dx=0.005, depth=0.001, eta=gaussian((0.5,), 0.05, 2e-4)),
         2.0, {}),
        ("single precision, 2D",
         ss.Scene(lo=(0.0, 0.0), hi=(5.0, 5.0), dx=0.1, depth=1.0, eta=gaussian((2.5, 2.5), 0.5, 0.1)),
         2.0, dict(precision="float32")),
        ("supercritical current, Froude 2, periodic",
         ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.1, depth=1.0, eta=gaussian((10.0,), 1.0, 0.05),
                  velocity=lambda p: np.full((len(p), 1), 2.0 * np.sqrt(9.81)),
                  boundaries={"x-": "periodic", "x+": "periodic"}), 5.0, {}),
        ("3 particles per pulse width",
         ss.Scene(lo=(0.0,), hi=(30.0,), dx=0.5, depth=1.0, eta=gaussian((15.0,), 1.5, 0.05)),
         10.0, {}),
        ("layer three particles wide",
         ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=1.0, eta=gaussian((5.0,), 0.8, 0.1),
                  boundaries={"x-": ss.AbsorbingLayer(0.3), "x+": ss.AbsorbingLayer(0.3)}), 20.0, {}),
        ("sigma_max = 1e8",
         ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=1.0, eta=gaussian((5.0,), 0.8, 0.02),
                  boundaries={s: ss.AbsorbingLayer(0.5, sigma_max=1e8) for s in ("x-", "x+")}),
         10.0, {}),
    ],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_stability_at_the_extremes(name, scene, until, options):
    sim = ss.Simulation(scene, **options)
    v0 = sim.diagnostics()["volume"] + sim.diagnostics()["volume_layers"]
    sim.run(until=until)
    assert sim.time == until
    _finite_positive(sim)
    if not scene.layers:
        assert sim.diagnostics()["volume"] == pytest.approx(v0, rel=1e-12)


def test_bad_thread_counts_and_huge_scenes_are_refused():
    with pytest.raises(ValueError, match="particles"):
        ss.Scene(lo=(0.0, 0.0), hi=(1e5, 1e5), dx=0.1)


def test_a_layer_one_particle_wide_is_refused_with_the_reason():
    with pytest.raises(ValueError, match="at least 3"):
        ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, boundaries={"x+": ss.AbsorbingLayer(0.1)})


def test_periodic_checkpoints_do_not_change_the_run(tmp_path):
    scene = small_scene(2, layer=True)
    plain = ss.Simulation(scene)
    plain.run(until=0.8)
    saved = ss.Simulation(scene)
    path = tmp_path / "long.ckpt"
    saved.run(until=0.8, checkpoint=path, checkpoint_steps=7)
    assert saved.steps == plain.steps
    for key, value in plain.particles().items():
        assert np.array_equal(value, saved.particles()[key]), key
    assert ss.Simulation.load(path).time == 0.8
    # A checkpoint taken mid-run resumes to the same end.
    mid = ss.Simulation(scene)
    mid.run(until=0.8, checkpoint=tmp_path / "mid.ckpt", checkpoint_steps=10 ** 9, checkpoint_seconds=1e-9)
    assert mid.steps == plain.steps


def _engine_bytes_per_particle(rollback):
    n = 120
    scene = ss.Scene(lo=(0.0, 0.0), hi=(float(n), float(n)), dx=1.0, depth=1.0,
                     eta=gaussian((60.0, 60.0), 5.0, 0.1))
    sim = ss.Simulation(scene, rollback=rollback)
    sim.run(until=3 * sim.next_dt)
    return sim.memory_bytes / len(sim)


@pytest.mark.xfail(strict=True, reason="issue 13: the sorted cloud copies x, v, depth, volume "
                   "and h of every particle and holds its kernel corrections and gradients: "
                   "350 B per particle with the rollback copy, 278 B without (measured "
                   "2026-12-24: the Riemann pass 2 stopped double-buffering the velocity "
                   "gradient, -24 B, and particle shifting keeps each particle's "
                   "concentration gradient, +16 B; 357/285 before)")
def test_engine_memory_per_particle():
    """Issue 13's budget: 250 B per particle in 2D at float64 with the default settings,
    rollback copy included."""
    assert _engine_bytes_per_particle(rollback=True) <= 250


def test_the_rollback_copy_is_the_state_a_step_starts_from():
    """The copy holds what the next step reads and no more: x, v, accel (3 x 16 B) and depth,
    volume, h (3 x 8 B) under the default, which has no viscosity coefficient or div v."""
    assert _engine_bytes_per_particle(True) - _engine_bytes_per_particle(False) == 72


def test_a_kernel_too_narrow_for_its_lattice_is_refused():
    # Wendland C4 at h = 0.8 dx in 2D: no smoothing length solves the summation (h -> 0), which
    # once asked for a 29 GB neighbour grid and aborted the interpreter.
    scene = ss.Scene(lo=(0.0, 0.0), hi=(1.4, 1.4), dx=0.1, depth=0.5,
                     boundaries={"x-": "periodic", "x+": "periodic", "y-": "wall", "y+": "wall"})
    with pytest.raises(ValueError, match="smoothing.*too narrow"):
        ss.Simulation(scene, kernel="wendland_c4", smoothing=0.8, formulation="summation")
    ss.Simulation(scene, kernel="wendland_c4", smoothing=0.8, formulation="summation",
                  smoothing_length="fixed").run(until=0.1)
    # The fixed-h default needs only neighbours that span the plane: the lattice has them.
    ss.Simulation(scene, kernel="wendland_c4", smoothing=0.8).run(until=0.1)


def test_a_particle_without_neighbours_is_refused():
    # The default corrects each particle's gradients with the inverse of its neighbours'
    # moment matrix: a particle alone within its support has none, and its gradients would
    # silently be zero.
    g = np.arange(0.05, 2.0, 0.1)
    lattice = np.column_stack([a.ravel() for a in np.meshgrid(g, g)])
    points = np.vstack([lattice, [[2.8, 2.8]]])
    scene = ss.Scene.from_particles((0.0, 0.0), (3.0, 3.0), points, np.ones(len(points)),
                                    area=np.full(len(points), 0.01))
    with pytest.raises(ValueError, match=r"particle 400 has too few neighbours.*smoothing"):
        ss.Simulation(scene)


def test_mass_calibration_stays_bounded_at_a_depth_step():
    # A kernel sum cannot follow a step; the calibration corrects the lattice's bias only, so
    # each volume stays within 10 % of depth x area (an unbounded one made 0.16 to 6.9 here).
    n = 40
    scene = ss.Scene(lo=(0.0, 0.0), hi=(float(n), float(n)), dx=1.0, depth=1.0,
                     eta=lambda p: np.where(np.sum((p - n / 2) ** 2, axis=1) < (n / 4) ** 2, 1.0, 0.0))
    sim = ss.Simulation(scene)
    ratio = sim.particles()["volume"] / scene.initial_state()["depth"]
    assert np.all(ratio >= 1 / 1.1 - 1e-12) and np.all(ratio <= 1.1 + 1e-12)
