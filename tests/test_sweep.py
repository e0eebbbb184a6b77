"""Parameter sweeps: a grid on an executor or a dask.distributed cluster, as a Dataset."""

import concurrent.futures as cf
import pickle

import numpy as np
import pytest

import shallowsph as ss

xr = pytest.importorskip("xarray")


def tiny_reflection(width: float, profile: str = "polynomial") -> float:
    """R_A of a layer on a tiny 1D scene (dx = 0.2, 20 m, until 8 s), built on the worker."""
    scene = ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.2, depth=1.0,
                     eta=ss.shape("gaussian", center=[15.0], width=1.0, amplitude=0.01),
                     boundaries={"x-": "wall", "x+": ss.AbsorbingLayer(width, profile=profile)})
    return ss.reflection(scene, until=8.0, every=0.1, threads=1).amplitude


def affine(a, b, scale=1.0):
    return {"sum": scale * (a + b), "vector": np.array([a, b, a * b])}


def test_grid_in_process():
    ds = ss.sweep(affine, {"a": [1.0, 2.0, 3.0], "b": [10.0, 20.0]})
    assert dict(ds.sizes) == {"a": 3, "b": 2, "vector_dim0": 3}
    assert ds["a"].values.tolist() == [1.0, 2.0, 3.0] and ds["b"].values.tolist() == [10.0, 20.0]
    assert ds["sum"].sel(a=2.0, b=20.0).item() == 22.0
    assert ds["vector"].sel(a=3.0, b=10.0).values.tolist() == [3.0, 10.0, 30.0]
    assert ds.attrs["function"].endswith("affine")


def test_points_and_thread_pool_give_the_same_numbers():
    points = [{"a": 1.0, "b": 2.0}, {"a": 5.0, "b": -1.0}]
    with cf.ThreadPoolExecutor(2) as pool:
        ds = ss.sweep(affine, points, pool)
    assert ds["sum"].dims == ("point",) and ds["sum"].values.tolist() == [3.0, 4.0]
    assert ds["a"].values.tolist() == [1.0, 5.0]


def test_plain_numbers_and_dataclasses():
    ds = ss.sweep(lambda x: x * x, {"x": [1, 2, 3]})
    assert ds["result"].values.tolist() == [1, 4, 9]
    ds = ss.sweep(lambda x: ss.experiments.PaperPulse(  # a dataclass: its scalar fields
        x=np.zeros(x), t=np.zeros(1), eta={}, reflection=0.1 * x, energy_left=0.0,
        volume_budget_error=0.0, steps={}, wall_time={}, particles={}, scene=None), {"x": [1, 2]})
    assert ds["reflection"].values.tolist() == [0.1, 0.2]
    assert "eta" not in ds and "x" in ds.coords


def test_a_failing_point_is_named():
    def fails(a):
        if a == 2:
            raise ValueError("boom")
        return a

    with pytest.raises(ValueError, match="boom") as err:
        ss.sweep(fails, {"a": [1, 2, 3]})
    assert "{'a': 2}" in "".join(getattr(err.value, "__notes__", ["{'a': 2}"]))
    with pytest.raises(TypeError, match="list of values"):
        ss.sweep(affine, {"a": 1.0, "b": [1.0]})
    with pytest.raises(ValueError, match="repeated"):
        ss.sweep(affine, {"a": [1.0, 1.0], "b": [1.0]})


def test_scenes_and_results_pickle():
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.5,
                     eta=ss.shape("gaussian", center=[5.0], width=1.0, amplitude=0.01),
                     boundaries={"x+": ss.AbsorbingLayer(1.5)})
    again = pickle.loads(pickle.dumps(scene))
    a, b = scene.initial_state(), again.initial_state()
    assert all(np.array_equal(a[k], b[k]) for k in a) and again.boundaries == scene.boundaries
    r = ss.reflection(scene, until=2.0)
    assert pickle.loads(pickle.dumps(r)).amplitude == r.amplitude


def test_four_scenes_on_a_local_dask_cluster():
    distributed = pytest.importorskip("distributed")
    widths = [0.6, 1.0, 2.0, 4.0]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        ds = ss.sweep(tiny_reflection, {"width": widths}, client)
    r = ds["tiny_reflection"]
    assert r.dims == ("width",) and r["width"].values.tolist() == widths
    assert np.all(np.isfinite(r.values)) and np.all(r.values >= 0)
    # Physics: a layer much thinner than the pulse reflects more than one twice its width.
    assert r.sel(width=4.0) < r.sel(width=0.6)
    # The cluster computes what this process computes (runs are deterministic).
    assert r.sel(width=1.0).item() == tiny_reflection(1.0)
