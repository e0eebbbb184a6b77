"""Issue 10 (architecture): one run driver, one constructor path, shapes that round-trip."""

import inspect

import numpy as np
import pytest

import shallowsph as ss
from shallowsph.experiments import paper_pulse_1d


def small_scene(layer=False):
    boundaries = {"x-": "wall", "x+": ss.AbsorbingLayer(1.0)} if layer else None
    return ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, boundaries=boundaries,
                    eta=ss.shape("gaussian", center=[6.0], width=0.8, amplitude=0.02))


def same_particles(a, b) -> bool:
    pa, pb = a.particles(), b.particles()
    return a.time == b.time and all(np.array_equal(pa[k], pb[k]) for k in pa)


def test_issue_10_load_keeps_the_preset_and_every_attribute(tmp_path):
    sim = ss.Simulation(small_scene(layer=True), preset="fast")
    sim.run(until=0.2)
    sim.save(tmp_path / "run.ckpt")
    back = ss.Simulation.load(tmp_path / "run.ckpt")
    assert back.preset == "fast"
    assert vars(back).keys() == vars(sim).keys()
    assert back.options == sim.options and back.user_options == sim.user_options
    assert back.precision == sim.precision and back.scene.boundaries == sim.scene.boundaries


def test_issue_10_load_refuses_a_scene_that_is_not_the_runs(tmp_path):
    sim = ss.Simulation(small_scene(layer=True))
    sim.save(tmp_path / "run.ckpt")
    assert ss.Simulation.load(tmp_path / "run.ckpt", scene=small_scene(layer=True)).time == 0.0
    with pytest.raises(ss.CheckpointError, match="not the one"):
        ss.Simulation.load(tmp_path / "run.ckpt", scene=small_scene(layer=False))


def test_a_run_resumes_on_any_number_of_threads_bitwise(tmp_path):
    """`Simulation.load(path, threads=N)` resumes on N worker threads (by default the saved
    run's): in 1D and 2D the continuation is bitwise the run that was not saved (which
    also lands on the save's time)."""
    plane = ss.Scene(lo=(0.0, 0.0), hi=(4.0, 3.0), dx=0.2,
                     boundaries={"x-": "wall", "x+": ss.AbsorbingLayer(1.0), "y-": "wall",
                                 "y+": "wall"},
                     eta=ss.shape("gaussian", center=[1.5, 1.5], width=0.6, amplitude=0.02))
    for scene in (small_scene(layer=True), plane):
        whole = ss.Simulation(scene, threads=2)
        whole.run(until=0.2)
        whole.run(until=0.4)
        part = ss.Simulation(scene, threads=2)
        part.run(until=0.2)
        part.save(tmp_path / "run.ckpt")
        assert ss.Simulation.load(tmp_path / "run.ckpt", scene).user_options["threads"] == 2
        one = ss.Simulation.load(tmp_path / "run.ckpt", scene, threads=1)
        assert one.user_options["threads"] == 1
        one.run(until=0.4)
        assert same_particles(one, whole)
        assert ss.Simulation.load(tmp_path / "run.ckpt", scene, threads=None).user_options[
            "threads"] is None
    with pytest.raises(ValueError, match="threads"):
        ss.Simulation.load(tmp_path / "run.ckpt", plane, threads=0)
    with pytest.raises(TypeError, match="threads"):
        ss.Simulation.load(tmp_path / "run.ckpt", plane, threads="all")


def test_knobs_after_the_scene_are_keyword_only():
    with pytest.raises(TypeError):
        ss.Simulation(small_scene(), "cubic_spline")
    with pytest.raises(TypeError, match="kernal"):
        ss.Simulation(small_scene(), kernal="cubic_spline")
    parameters = inspect.signature(ss.Simulation).parameters
    assert list(parameters)[0] == "scene"
    assert all(p.kind is p.KEYWORD_ONLY for name, p in parameters.items() if name != "scene")
    assert parameters["kernel"].default == "wendland_c2"


def test_run_steps_takes_exactly_those_steps_and_the_same_steps():
    whole = ss.Simulation(small_scene())
    whole.run(until=0.5)
    pieces = ss.Simulation(small_scene())
    while pieces.time < 0.5:
        before = pieces.steps
        pieces.run(until=0.5, steps=3)
        assert pieces.steps - before <= 3
    assert pieces.steps == whole.steps and same_particles(pieces, whole)
    free = ss.Simulation(small_scene())
    dt = free.next_dt
    free.run(steps=7)
    assert free.steps == 7 and 0 < free.time
    assert free.time == pytest.approx(7 * dt, rel=0.05)
    free.run(steps=0)
    assert free.steps == 7
    with pytest.raises(TypeError, match="until"):
        free.run()


def test_checkpoints_combine_with_output_and_gauges_without_changing_the_run(tmp_path):
    pytest.importorskip("xarray")
    runs = {}
    for name, extra in (("plain", {}),
                        ("saved", dict(checkpoint=tmp_path / "run.ckpt", checkpoint_steps=5))):
        sim = ss.Simulation(small_scene(layer=True))
        every_step, sampled = ss.Gauges([[3.0]]), ss.Gauges([[7.0]], every=0.05)
        times = []
        sim.run(until=0.6, every=0.2, gauges=[every_step, sampled], output=tmp_path / f"{name}.nc",
                callback=lambda s: times.append(s.time), **extra)
        runs[name] = (sim, every_step, sampled, times)
    (a, ga, sa, ta), (b, gb, sb, tb) = runs["plain"], runs["saved"]
    assert same_particles(a, b) and a.steps == b.steps
    assert np.array_equal(ga.depth, gb.depth) and np.array_equal(sa.t, sb.t)
    assert ta == tb == [0.0, 0.2, 0.4, 0.6]
    assert ss.Simulation.load(tmp_path / "run.ckpt").time == 0.6
    # Recording every step leaves the run as it is without recording.
    bare = ss.Simulation(small_scene(layer=True))
    bare.run(until=0.6, every=0.2, gauges=ss.Gauges([[7.0]], every=0.05))
    assert same_particles(bare, a)


def test_a_scene_of_shapes_round_trips_to_toml():
    scene = ss.Scene(lo=(0.0,), hi=(12.0,), dx=0.2,
                     depth=ss.shape("linear", value=1.0, gradient=[-0.02]),
                     eta=ss.scenefile.Pulses([ss.shape("gaussian", center=[4.0], width=1.0,
                                                       amplitude=0.01),
                                              ss.shape("sech2", position=8.0, width=0.5,
                                                       amplitude=0.005)]),
                     velocity=ss.shape("dam_break", position=6.0, left=[0.1], right=[0.0]),
                     boundaries={"x+": ss.AbsorbingLayer(1.0, profile="constant")})
    again = ss.Scene.from_toml(scene.to_toml())
    assert again.to_toml() == scene.to_toml()
    sa, sb = scene.initial_state(), again.initial_state()
    assert all(np.array_equal(sa[k], sb[k]) for k in sa)


def test_the_default_scene_is_built_from_shapes_and_its_run_file_stores_toml():
    result = paper_pulse_1d(length=20.0, dx=0.2, frame_interval=0.5, frames=1)
    attrs = ss.io.scene_attributes(result.scene)
    assert attrs["scene_format"] == "toml"
    again = ss.Scene.from_toml(attrs["scene"])
    sa, sb = result.scene.initial_state(), again.initial_state()
    assert all(np.array_equal(sa[k], sb[k]) for k in sa)
    assert again.boundaries == result.scene.boundaries


def test_the_default_scene_measures_the_layer_alone():
    """The main job's reflection compares the layered run with an unbounded one on the same
    scheme, so it measures the layer, not a change of scheme: issue 11's target for the
    default, at most 0.05 % of the incident amplitude at width 2w (0.016 % measured; before
    this test the unbounded run still used the continuity formulation, which the default
    no longer switches to near a layer, and the main job printed 36.8 %)."""
    result = paper_pulse_1d()
    assert result.reflection <= 5e-4
    assert result.volume_budget_error <= 1e-12
