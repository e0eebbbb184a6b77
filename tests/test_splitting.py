"""Particle splitting (``split_spacing``; in the absorbing layers by default,
``layer_split_spacing``): a flow that stretches the particles for good, such as a mean
current drawing water out of an absorbing layer, keeps its resolution.

The bore cases are issue 11's bores through layers (targets: Stoker's middle state within
1 % once both waves have left); the rest is what a run with a growing particle count must
keep: the water budget, bitwise restarts, run files, clean refusals.
"""

import numpy as np
import pytest

import shallowsph as ss
from shallowsph._datasets import Recorder

H_STAR, U_STAR = ss.analysis.stoker_star_state(1.0, 0.5)


def _bore(dim, dx, width=0.6, half_length=10.0, **layer):
    boundaries = {"x-": ss.AbsorbingLayer(width=2.0, **layer),
                  "x+": ss.AbsorbingLayer(width=2.0, **layer)}
    lo, hi = (-half_length,), (half_length,)
    if dim == 2:
        lo, hi = (-half_length, 0.0), (half_length, width)
        boundaries.update({"y-": "periodic", "y+": "periodic"})
    return ss.Scene(lo=lo, hi=hi, dx=dx, boundaries=boundaries,
                    depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5))


def _star_errors(sim):
    p = sim.particles()
    inside = ~p["in_layer"]
    return (np.max(np.abs(p["depth"][inside] - H_STAR)) / H_STAR,
            np.max(np.abs(p["velocity"][inside, 0] - U_STAR)) / U_STAR)


def test_a_bore_leaves_through_absorbing_layers_with_splitting_1d():
    """The 1.0 | 0.5 m dam break with 2 m layers on both ends: by 8 s both waves have left
    (the rarefaction's tail at 5.7 s), and the domain holds h*, u* within 1 % (without
    splitting u* misses by 2.2 % beside the left layer, which the outflow drains of
    particles: tests/test_scheme.py)."""
    sim = ss.Simulation(_bore(1, 0.02), split_spacing=1.5)
    n = len(sim)
    sim.run(until=8.0)
    ids = sim.particles()["id"]
    # Daughters were made (new ids) in the left layer, and the right layer merged some.
    assert ids.max() >= n and len(sim) < ids.max() + 1
    assert len(np.unique(ids)) == len(ids)
    depth_error, velocity_error = _star_errors(sim)
    assert depth_error <= 0.01 and velocity_error <= 0.01, (depth_error, velocity_error)


@pytest.mark.slow
def test_by_default_a_bore_keeps_the_middle_state_within_one_percent_for_two_minutes_1d():
    """Issue 11's 1D bore (dx = 0.02, 2 m layers, the default options) for 120 s, about a
    hundred times the time the current takes through a layer: every particle of the domain
    within 1 % of u* and h* at 40, 80 and 120 s. Measured 0.79 / 0.96 / 0.97 % in u* (of
    which -0.67 % is the right layer's floor: its still-water target's incoming invariant is
    not the one behind the bore); before the adjoint coupling (docs/scheme.md, finding 12)
    the worst particle reached 1.70 % at 120 s."""
    sim = ss.Simulation(_bore(1, 0.02))
    for t in (40.0, 80.0, 120.0):
        sim.run(until=t)
        depth_error, velocity_error = _star_errors(sim)
        assert depth_error <= 0.01 and velocity_error <= 0.01, (t, depth_error, velocity_error)


@pytest.mark.slow
def test_a_planar_bore_leaves_through_split_layers_with_splitting_2d():
    """The same bore across a channel periodic in y (dx = 0.05 m, 0.6 m wide, 12 m long, so
    that both waves have left by 3.4 s) through split layers: at 6 s within issue 11's 2D
    bound, 2 % of the step's states (the 1D bound is 1 %: at this dx the 2D run sits at
    0.3-0.6 % in depth and 0.7-1.1 % in velocity between 4 and 6 s) and planar (|v_y| at
    round-off), with the default: the layers' particles split, the domain's never. Without
    splitting a 20 m channel's run stops at 6.6 s: the outflow stretches the left layer's
    particles until their kernel no longer fits the period."""
    sim = ss.Simulation(_bore(2, 0.05, half_length=6.0))
    sim.run(until=6.0)
    depth_error, velocity_error = _star_errors(sim)
    assert depth_error <= 0.02 and velocity_error <= 0.02, (depth_error, velocity_error)
    assert np.max(np.abs(sim.particles()["velocity"][:, 1])) <= 1e-10


def test_by_default_a_bore_leaves_through_layers_that_refill_over_a_long_run():
    """The 1D bore with the default options (the layers split and merge, the domain's
    particles never) run 40 s, about 35 times the time the current takes through a layer:
    the count stays bounded (the right layer merges what the left one makes), every id is
    unique, the water budget closes to round-off, and the domain's mean errors against h*
    and u* stay within issue 11's bound for bores through layers in 2D, 2 % (at this dx
    its worst particle is 0.8-1.5 % off; docs/absorbing-layers.md)."""
    sim = ss.Simulation(_bore(1, 0.05))
    n, start = len(sim), sim.diagnostics()
    for t in (8.0, 16.0, 24.0, 32.0, 40.0):
        sim.run(until=t)
        p = sim.particles()
        assert 0.8 * n <= len(sim) <= 1.5 * n, (t, len(sim), n)
        assert len(np.unique(p["id"])) == len(sim)
        inside = ~p["in_layer"]
        assert np.mean(np.abs(p["depth"][inside] / H_STAR - 1)) <= 0.02, t
        assert np.mean(np.abs(p["velocity"][inside, 0] / U_STAR - 1)) <= 0.02, t
    assert p["id"].max() >= n
    d = sim.diagnostics()
    total = d["volume"] + d["volume_layers"]
    expected = start["volume"] + start["volume_layers"] + d["volume_sink"]
    assert abs(total - expected) <= 1e-12 * expected


def test_a_long_run_that_reaches_the_particle_cap_stops_cleanly_and_keeps_its_budget():
    """The 1D bore with a layer on the left only and a wall 30 m to the right, so that no
    layer takes the current in and merges its particles: the current draws the left layer's
    water into the domain until the reflected bore comes back. With a cap of 1.2 times the
    initial count splitting stops at the cap, the left layer empties again, and the run
    stops with LayerEmptied, which names the cap, rather than going on wrong; the state is
    finite and the water budget closes to round-off. (With a layer on both ends the right
    one's merges free room as fast as the left one splits: a cap one above the start ran
    24 s of the bore of the tests above.)"""
    scene = ss.Scene(lo=(-10.0,), hi=(30.0,), dx=0.05,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5),
                     boundaries={"x-": ss.AbsorbingLayer(width=2.0), "x+": "wall"})
    cap = int(1.2 * scene.n_particles)
    sim = ss.Simulation(scene, split_spacing=1.5, max_particles=cap)
    start = sim.diagnostics()
    with pytest.raises(ss.LayerEmptied, match=r"x-.*max_particles=%d" % cap):
        sim.run(until=24.0)
    assert len(sim) == cap and sim.time < 24.0
    p = sim.particles()
    assert np.all(np.isfinite(p["velocity"])) and np.all(p["depth"] > 0)
    d = sim.diagnostics()
    total = d["volume"] + d["volume_layers"]
    expected = start["volume"] + start["volume_layers"] + d["volume_sink"]
    assert abs(total - expected) <= 1e-12 * expected
    assert abs(d["volume"] - start["volume"] - d["volume_exchanged"]) <= 1e-12 * expected


@pytest.mark.slow
@pytest.mark.parametrize("dim", [1, 2])
def test_a_layer_a_current_empties_stops_the_run_and_names_the_fix(dim):
    """The same bore with the layers' splitting turned off (``layer_split_spacing=None``):
    the current behind its waves carries the left layer's particles into the domain, and
    the run stops with LayerEmptied (naming the layer and the option) as the domain beside the layer passes about 1 % (in 1D 0.4 % in
    depth and 1.1 % in velocity when it fires; asserted against issue 11's 2 % for bores
    through layers, so that a guard that lets the run into the wrong regime fails);
    unguarded, u* was off by 2.2 % at 8 s and 5.5 % at 12 s in 1D, and all the particles
    were in the right layer by 40 s. In 2D (a channel 2 m wide, periodic
    in y, dx = 0.1) the guard fires first, as the domain's waves leave, and the run without
    it diverged at 7 s once the stretched kernels outgrew the channel. With the default
    (the layers refill) the same runs go on past the time the guard stopped them."""
    dx, width = (0.02, 0.6) if dim == 1 else (0.1, 2.0)
    sim = ss.Simulation(_bore(dim, dx, width=width), layer_split_spacing=None)
    with pytest.raises(ss.LayerEmptied, match=r"layer x- emptied.*layer_split_spacing=1\.5"):
        sim.run(until=12.0)
    stopped = sim.time
    assert 0.0 < stopped < 12.0
    p = sim.particles()
    assert np.all(np.isfinite(p["velocity"])) and np.all(p["depth"] > 0)
    if dim == 1:
        depth_error, velocity_error = _star_errors(sim)
        assert depth_error <= 0.02 and velocity_error <= 0.02, (depth_error, velocity_error)
    refilled = ss.Simulation(_bore(dim, dx, width=width))
    refilled.run(until=stopped + 2.0)
    assert refilled.particles()["id"].max() >= len(sim)


@pytest.mark.parametrize("dim", [1, 2])
def test_volume_momentum_and_energy_survive_splitting(dim):
    """A periodic box whose flow stretches the particles about x = 0 (v_x = sin(2 pi x/L)
    m/s, Froude 0.3): splitting adds particles, the volume stays the same to round-off of a
    reordered sum, the momentum at round-off, and the total energy, which the split itself
    keeps exactly, grows by at most 1 % of the wave energy (issue 11's bound for the
    default; with the parent's velocity for both daughters it gained 0.2 % in 1D at any
    dx, with the flow's velocity where they stand 0.024 % at this dx, see
    rust/core/src/refinement.rs)."""
    length, dx = 6.0, (0.05 if dim == 1 else 0.15)

    def velocity(p):
        v = np.zeros_like(p)
        v[:, 0] = np.sin(2 * np.pi * p[:, 0] / length)
        return v

    sides = {s: "periodic" for s in ("x-", "x+", "y-", "y+")[: 2 * dim]}
    scene = ss.Scene(lo=(0.0,) * dim, hi=(length,) * dim, dx=dx, depth=1.0,
                     velocity=velocity, boundaries=sides)
    sim = ss.Simulation(scene, split_spacing=1.1)
    start, n = sim.diagnostics(), len(sim)
    sim.run(until=1.0)
    assert len(sim) > n
    d = sim.diagnostics()
    assert abs(d["volume"] - start["volume"]) <= 1e-15 * len(sim) * start["volume"]
    momentum = np.sum(sim.particles()["volume"][:, None] * sim.particles()["velocity"], axis=0)
    assert np.max(np.abs(momentum)) <= 1e-13 * start["volume"]
    assert d["energy"] <= start["energy"] + 0.01 * start["wave_energy"]


def test_a_restart_with_splitting_is_bitwise_and_its_run_file_grows_with_the_count(tmp_path):
    xr = pytest.importorskip("xarray")
    sim = ss.Simulation(_bore(1, 0.05), split_spacing=1.5)
    n = len(sim)
    sim.run(until=5.0, every=1.0, output=tmp_path / "run.nc")
    at_five = sim.particles()
    assert at_five["id"].max() >= n  # split, and merged in the right layer
    sim.save(tmp_path / "run.ckpt")
    again = ss.Simulation.load(tmp_path / "run.ckpt", sim.scene)
    sim.run(until=7.0)
    again.run(until=7.0)
    for key in ("position", "velocity", "depth", "volume", "id"):
        np.testing.assert_array_equal(sim.particles()[key], again.particles()[key])
    assert sim.diagnostics()["wave_energy"] == again.diagnostics()["wave_energy"]
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert ds.sizes["particle"] >= max(n, len(at_five["id"]))
        first, last = ds.depth.isel(time=0), ds.depth.isel(time=-1)
        assert int(np.isfinite(first).sum()) == n
        assert int(np.isfinite(last).sum()) == len(at_five["id"])
        assert set(np.unique(ds.in_layer.isel(time=0).values[n:])) <= {-1}
        np.testing.assert_array_equal(ds.particle_id.isel(time=0).values[:n], np.arange(n))
        ids = ds.particle_id.isel(time=-1).values
        np.testing.assert_array_equal(ids[: len(at_five["id"])], at_five["id"])
        assert set(np.unique(ids[len(at_five["id"]):])) <= {-1}
        np.testing.assert_array_equal(last.values[: len(at_five["id"])], at_five["depth"])


def test_a_run_file_grows_its_rows_as_splitting_adds_particles(tmp_path):
    """The bore with a layer on the left only and a wall 30 m to the right, so that the
    count grows (nothing merges): the file written as the run goes grows its rows with the
    count (a NetCDF-3 file's only growing dimension is time, so it is rewritten, with a
    quarter more room each time), and holds what a recording in memory holds: every
    snapshot as many rows as the most particles any had, the unused ones NaN and -1."""
    xr = pytest.importorskip("xarray")
    scene = ss.Scene(lo=(-10.0,), hi=(30.0,), dx=0.05,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5),
                     boundaries={"x-": ss.AbsorbingLayer(width=2.0), "x+": "wall"})
    streamed = ss.Simulation(scene)
    streamed.run(until=20.0, every=1.0, output=tmp_path / "run.nc")
    recorded = ss.Simulation(scene)
    recorder = Recorder(recorded)
    counts = []
    for t in np.arange(0.0, 20.0 + 1e-9, 1.0):
        recorded.run(until=float(t))
        recorder.snapshot()
        counts.append(len(recorded))
    assert counts[-1] > 1.25 * counts[0], counts  # grown past the first rewrite's room
    in_memory = recorder.to_dataset()
    assert in_memory.sizes["particle"] == max(counts)
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert max(counts) <= ds.sizes["particle"] <= 1.25 * max(counts) + 1
        assert ds.sizes["time"] == len(counts)
        for name in ("x", "u", "depth", "eta", "volume", "in_layer", "particle_id"):
            np.testing.assert_array_equal(ds[name].values[:, : max(counts)],
                                          in_memory[name].values, err_msg=name)
        for k, count in enumerate(counts):
            assert int(np.isfinite(ds.depth.values[k]).sum()) == count
            assert set(np.unique(ds.particle_id.values[k, count:])) <= {-1}
            assert set(np.unique(ds.in_layer.values[k, count:])) <= {-1}
        np.testing.assert_array_equal(ds.particle.values, np.arange(ds.sizes["particle"]))
        assert ds.attrs["status"] == "complete"


def test_a_run_file_whose_growth_fails_keeps_the_snapshots_before(tmp_path, monkeypatch):
    """If rewriting the file for more rows fails (a full disk), the run stops with
    OutputError and the file keeps the snapshots written before, with no leftover."""
    xr = pytest.importorskip("xarray")
    from shallowsph import _datasets

    def full_disk(self, grown, old, width):
        grown.write_bytes(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(_datasets._Stream, "_copy_grown", full_disk)
    scene = ss.Scene(lo=(-10.0,), hi=(30.0,), dx=0.05,
                     depth=lambda p: np.where(p[:, 0] < 0.0, 1.0, 0.5),
                     boundaries={"x-": ss.AbsorbingLayer(width=2.0), "x+": "wall"})
    sim = ss.Simulation(scene)
    n = len(sim)
    with pytest.raises(ss.OutputError, match="No space left"):
        sim.run(until=20.0, every=1.0, output=tmp_path / "run.nc")
    assert len(sim) > n
    assert sorted(f.name for f in tmp_path.iterdir()) == ["run.nc"]
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert ds.sizes["particle"] == n and ds.sizes["time"] >= 2
        assert np.all(np.isfinite(ds.depth.values))


def test_splitting_is_refused_where_it_cannot_work():
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=1.0)
    with pytest.raises(ValueError, match="split_spacing"):
        ss.Simulation(scene, split_spacing=1.0)
    with pytest.raises(ValueError, match="split_spacing.*Riemann"):
        ss.Simulation(scene, split_spacing=1.5, formulation="summation")
    with pytest.raises(ValueError, match="max_particles"):
        ss.Simulation(scene, split_spacing=1.5, max_particles=0)
    with pytest.raises(ValueError, match="max_particles=100 leaves no room.*100 particles"):
        ss.Simulation(scene, split_spacing=1.5, max_particles=100)
    with pytest.raises(ValueError, match="max_particles=500 caps particle splitting, which is off"):
        ss.Simulation(scene, max_particles=500)
    # The layers' default refilling: off without layers and under the older formulations
    # (which cannot split), refused where asked for with one of them.
    layered = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=1.0,
                       boundaries={"x-": ss.AbsorbingLayer(width=1.0, split=False), "x+": "wall"})
    assert ss.Simulation(layered).user_options["layer_split_spacing"] == 1.5
    assert ss.Simulation(scene).user_options["layer_split_spacing"] is None
    assert ss.Simulation(scene, layer_split_spacing=1.5).user_options["layer_split_spacing"] is None
    for formulation in ("summation", "continuity"):
        sim = ss.Simulation(layered, formulation=formulation)
        assert sim.user_options["layer_split_spacing"] is None
        with pytest.raises(ValueError, match="layer_split_spacing.*Riemann"):
            ss.Simulation(layered, formulation=formulation, layer_split_spacing=1.5)
    with pytest.raises(ValueError, match="layer_split_spacing"):
        ss.Simulation(layered, layer_split_spacing=0.9)
    with pytest.raises(ValueError, match="max_particles=500 caps particle splitting, which is off"):
        ss.Simulation(layered, layer_split_spacing=None, max_particles=500)
