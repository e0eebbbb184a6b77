"""TOML scene files: the schema, its errors, shapes, and writing scenes back."""

import inspect
import pickle

import numpy as np
import pytest

import shallowsph as ss
from shallowsph import scenefile as sf
from shallowsph.scenefile import SceneFileError

PULSE = """
[scene]
lo = [0.0]
hi = [20.0]
dx = 0.2
depth = 1.0
gravity = 9.8

[[scene.eta]]
shape = "gaussian"
center = [12.0]
width = 1.0
amplitude = 0.01

[[scene.eta]]
shape = "sech2"
position = 6.0
width = 1.5
amplitude = -0.004

[scene.velocity]
shape = "uniform"
value = [0.02]

[scene.boundaries]
"x-" = "wall"
"x+" = { width = 2.0, profile = "constant", sigma_max = 4.0, damp = "both" }

[simulation]
kernel = "cubic_spline"
smoothing = 1.4
switch = "none"
cfl = 0.2

[run]
until = 3.0
every = 0.5
output = "out.nc"
gauges = { points = [[5.0], [15.0]], every = 0.1, names = ["a", "b"] }
"""


def same_state(a: ss.Scene, b: ss.Scene) -> bool:
    sa, sb = a.initial_state(), b.initial_state()
    return all(np.array_equal(sa[k], sb[k]) for k in sa) and a.boundaries == b.boundaries


def test_file_maps_onto_scene_layer_and_simulation_arguments():
    f = sf.loads(PULSE)
    scene = f.scene
    assert scene.lo == (0.0,) and scene.hi == (20.0,) and scene.dx == 0.2
    assert scene.gravity == 9.8 and scene.depth == 1.0
    assert scene.boundaries["x-"] == "wall"
    assert scene.boundaries["x+"] == ss.AbsorbingLayer(2.0, profile="constant", sigma_max=4.0)
    assert f.simulation == {"kernel": "cubic_spline", "smoothing": 1.4, "switch": None, "cfl": 0.2}
    sim = f.make_simulation()
    assert sim.options["kernel"] == "cubic_spline" and sim.options["switch"] is None
    assert f.run["until"] == 3.0 and f.run["every"] == 0.5 and f.run["output"] == "out.nc"
    g = f.make_gauges()
    assert g.names == ["a", "b"] and g.every == 0.1 and g.points.tolist() == [[5.0], [15.0]]


def test_the_pulse_list_adds_up_and_shapes_evaluate_as_documented():
    scene = ss.Scene.from_toml(PULSE)
    p = np.array([[12.0], [6.0], [13.0]])
    expected = 0.01 * np.exp(-(((p[:, 0] - 12.0) / 1.0) ** 2)) - 0.004 / np.cosh((p[:, 0] - 6.0) / 1.5) ** 2
    assert np.allclose(scene.eta(p), expected, rtol=1e-14, atol=0)
    state = scene.initial_state()
    inside = scene.in_domain(state["position"])
    assert np.allclose(state["velocity"][inside], 0.02)
    assert np.allclose(state["depth"][inside], 1.0 + scene.eta(state["position"][inside]))


@pytest.mark.parametrize("table, points, expected", [
    ({"shape": "uniform", "value": 0.3}, [[1.0], [5.0]], [0.3, 0.3]),
    ({"shape": "dam_break", "position": 2.0, "left": 0.5, "right": 0.1}, [[1.0], [3.0]], [0.5, 0.1]),
    ({"shape": "dam_break", "position": 2.0, "left": 0.5, "right": 0.1, "smooth": 1.0},
     [[2.0]], [0.3]),
    ({"shape": "box", "lo": [1.0], "hi": [2.0], "value": 0.2}, [[1.5], [2.5]], [0.2, 0.0]),
    ({"shape": "linear", "value": 1.0, "gradient": [0.1], "origin": [2.0]}, [[4.0]], [1.2]),
    ({"shape": "cosine", "amplitude": 0.1, "wavelength": 4.0}, [[0.0], [2.0]], [0.1, -0.1]),
    ({"shape": "sech2", "position": 3.0, "width": 2.0, "amplitude": 0.1}, [[3.0]], [0.1]),
    ({"shape": "gaussian", "center": [1.0, 2.0], "width": [1.0, 2.0], "amplitude": 0.1},
     [[1.0, 2.0], [2.0, 4.0]], [0.1, 0.1 * np.exp(-2.0)]),
])
def test_shapes(table, points, expected):
    s = sf.shape(table["shape"], **{k: v for k, v in table.items() if k != "shape"})
    assert np.allclose(s(np.array(points)), expected, rtol=1e-12, atol=1e-15)
    assert s.to_dict()["shape"] == table["shape"]
    assert pickle.loads(pickle.dumps(s)) == s


def test_vector_shapes_give_velocities():
    v = ss.shape("dam_break", position=5.0, left=[0.1, 0.0], right=[0.0, -0.2])
    out = v(np.array([[1.0, 0.0], [9.0, 0.0]]))
    assert out.shape == (2, 2) and out.tolist() == [[0.1, 0.0], [0.0, -0.2]]


def test_scene_round_trips_through_toml(tmp_path):
    scene = ss.Scene.from_toml(PULSE)
    text = scene.to_toml()
    again = ss.Scene.from_toml(text)
    assert same_state(scene, again)
    assert again.to_toml() == text
    path = tmp_path / "scene.toml"
    scene.to_toml(path)
    assert same_state(ss.Scene.from_toml(path), scene)
    assert same_state(ss.Scene.from_toml(str(path)), scene)


def test_2d_scene_with_layers_round_trips():
    layer = ss.AbsorbingLayer(1.0, profile="shifted_hyperbolic", split=False)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(4.0, 3.0), dx=0.25, depth=ss.shape("uniform", value=0.8),
                     eta=ss.shape("gaussian", center=[2.0, 1.5], width=0.5, amplitude=0.01),
                     velocity=ss.shape("uniform", value=[0.0, 0.05]),
                     boundaries={"x-": layer, "x+": layer, "y-": "periodic", "y+": "periodic"},
                     corners="max")
    again = ss.Scene.from_toml(scene.to_toml())
    assert same_state(scene, again) and again.corners == "max"


def test_simulation_options_round_trip():
    scene = ss.Scene.from_toml(PULSE)
    sim = sf.loads(PULSE).make_simulation()
    text = sf.dumps(scene, simulation=sim, run={"until": 2.0, "gauges": {"points": [[3.0]]}})
    f = sf.loads(text)
    again = f.make_simulation()
    assert again.options == sim.options and again.precision == sim.precision
    assert f.run["until"] == 2.0 and f.run["gauges"]["points"].tolist() == [[3.0]]


def test_scenes_from_files_pickle_for_sweeps():
    scene = ss.Scene.from_toml(PULSE)
    assert same_state(pickle.loads(pickle.dumps(scene)), scene)


def test_python_functions_cannot_be_written():
    scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.5, eta=lambda p: 0.01 * np.exp(-p[:, 0] ** 2))
    with pytest.raises(SceneFileError, match=r"`eta` is a Python function.*shape"):
        scene.to_toml()
    explicit = ss.Scene.from_particles((0.0,), (1.0,), position=[[0.25], [0.75]], depth=[1.0, 1.0])
    with pytest.raises(SceneFileError, match="explicit particles"):
        explicit.to_toml()


def test_every_constructor_argument_has_a_key():
    """One to one: each Scene, AbsorbingLayer and Simulation parameter is a key."""
    scene_keys = [k for k in inspect.signature(ss.Scene.__init__).parameters if k != "self"]
    layer_keys = [k for k in inspect.signature(ss.AbsorbingLayer.__init__).parameters if k != "self"]
    sim_keys = [k for k in inspect.signature(ss.Simulation.__init__).parameters
                if k not in ("self", "scene")]
    for table, keys in (("scene", scene_keys), ("simulation", sim_keys)):
        with pytest.raises(SceneFileError) as err:
            sf.loads(PULSE.replace(f"[{table}]\n", f"[{table}]\nbogus = 1\n", 1))
        message = str(err.value)
        assert f"`{table}`" in message and "bogus" in message
        assert all(k in message for k in keys)
    with pytest.raises(SceneFileError) as err:
        sf.loads(PULSE.replace("{ width = 2.0,", "{ width = 2.0, bogus = 1,"))
    assert "scene.boundaries.x+" in str(err.value)
    assert all(k in str(err.value) for k in layer_keys)


@pytest.mark.parametrize("old, new, words", [
    ("dx = 0.2", "dx = -1.0", ["scene", "dx", "> 0"]),
    ("dx = 0.2", "dx = \"small\"", ["scene", "dx", "number"]),
    ("dx = 0.2\n", "", ["scene", "needs `dx`"]),
    ('shape = "gaussian"', 'shape = "gausian"', ["scene.eta[0].shape", "gausian", "gaussian, sech2"]),
    ("center = [12.0]\n", "", ["scene.eta[0]", "needs `center`"]),
    ("center = [12.0]", "center = [12.0, 3.0]", ["scene.eta[0].center", "1 entries", "1D"]),
    ("width = 1.0\namp", "widht = 1.0\namp", ["scene.eta[0]", "unknown key 'widht'", "width"]),
    ('value = [0.02]', 'value = 0.02', ["scene.velocity", "1-component"]),
    ('"x-" = "wall"', '"x-" = "open"', ["scene.boundaries.x-", "'wall', 'periodic'", "width"]),
    ('"x-" = "wall"', '"z-" = "wall"', ["scene.boundaries", "unknown side 'z-'", "x-, x+"]),
    ('profile = "constant"', 'profile = "cosh"', ["scene.boundaries.x+", "profile", "polynomial"]),
    ("{ width = 2.0, ", "{ ", ["scene.boundaries.x+", "needs `width`"]),
    ('kernel = "cubic_spline"', 'kernel = "gauss"', ["simulation", "kernel", "wendland_c2"]),
    ("until = 3.0", "until = -3.0", ["run.until", "> 0"]),
    ("[run]", "[runs]", ["top level", "runs", "scene, simulation, run"]),
    ("points = [[5.0], [15.0]]", "points = [[5.0, 1.0]]", ["run.gauges.points", "1-number"]),
    ("[scene]", "[scene", ["invalid TOML"]),
])
def test_schema_errors_name_the_key_and_what_is_allowed(old, new, words):
    assert old in PULSE
    with pytest.raises(SceneFileError) as err:
        f = sf.loads(PULSE.replace(old, new, 1))
        f.make_simulation()
    for word in words:
        assert word in str(err.value), (word, str(err.value))


def test_errors_are_value_errors_and_shallowsph_errors():
    with pytest.raises(ValueError):
        ss.Scene.from_toml("[scene]\nlo = [0.0]\n")
    with pytest.raises(ss.ShallowSphError):
        ss.Scene.from_toml("[scene]\nlo = [0.0]\n")


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[scene]\nlo = [0.0]\nhi = [1.0]\ndx = 0.1\ndepth = -2.0\n")
    with pytest.raises(SceneFileError, match=r"bad\.toml.*depth"):
        ss.Scene.from_toml(path)
    with pytest.raises(FileNotFoundError):
        ss.Scene.from_toml("missing.toml")


def test_unknown_shape_name_is_refused_in_python_too():
    with pytest.raises(SceneFileError, match="allowed: uniform, gaussian"):
        ss.shape("sine", amplitude=1.0)
