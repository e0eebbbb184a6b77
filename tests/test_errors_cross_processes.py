"""Issue 14: the package's exceptions cross process boundaries (sweeps on process pools and
Dask pickle them), arriving as the same classes."""

import pickle

import numpy as np
import pytest

import shallowsph as ss


@pytest.mark.parametrize("cls", [ss.ShallowSphError, ss.SimulationDiverged])
def test_exceptions_pickle_as_their_own_class(cls):
    assert cls.__module__ == "shallowsph._core"
    back = pickle.loads(pickle.dumps(cls("what went wrong")))
    assert type(back) is cls and str(back) == "what went wrong"


def test_a_real_divergence_pickles_and_is_caught_as_such():
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=0.1,
                     eta=lambda p: np.where(p[:, 0] < 5.0, 5.0, 0.0))
    sim = ss.Simulation(scene, cfl=1.0, formulation="summation", viscosity="none")
    with pytest.raises(ss.SimulationDiverged) as info:
        sim.run(until=50.0)
    with pytest.raises(ss.SimulationDiverged, match="diverged"):
        raise pickle.loads(pickle.dumps(info.value))


def test_an_infinite_checkpoint_interval_is_refused_cleanly(tmp_path):
    # It panicked in Duration::from_secs_f64 (a PanicException, not a ShallowSphError); the
    # driver now refuses it up front, and the core treats an unbounded wall limit as none.
    sim = ss.Simulation(ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1))
    with pytest.raises(ValueError, match="checkpoint_seconds"):
        sim.run(until=0.2, checkpoint=tmp_path / "run.ckpt", checkpoint_seconds=float("inf"))
    sim.run(until=0.2, checkpoint=tmp_path / "run.ckpt", checkpoint_seconds=1e300)
    assert sim.time == 0.2 and (tmp_path / "run.ckpt").is_file()
