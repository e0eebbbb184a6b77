"""Scene files: TOML documents that map one to one onto :class:`~shallowsph.Scene`,
:class:`~shallowsph.AbsorbingLayer` and :class:`~shallowsph.Simulation` arguments.

A scene file has up to three tables::

    [scene]                      # Scene(...) arguments
    lo = [0.0]
    hi = [60.0]
    dx = 0.1
    depth = 1.0                  # a number, or a shape table (a sloping bed, ...)

    [[scene.eta]]                # the pulse list: shapes summed into the initial elevation
    shape = "gaussian"
    center = [45.0]
    width = 1.5
    amplitude = 0.01

    [scene.boundaries]
    "x-" = "wall"
    "x+" = { width = 3.0 }       # a table is an AbsorbingLayer(...): width, profile, ...

    [simulation]                 # Simulation(...) keyword arguments
    kernel = "wendland_c2"

    [run]                        # what `shallowsph run` does with it
    until = 20.0
    every = 1.0
    output = "pulse.nc"
    gauges = { points = [[30.0], [50.0]], every = 0.05 }

Initial fields (``depth``, ``eta``, ``velocity``) are a number (``velocity``: a list of
``dim`` numbers), a shape table, or a list of shape tables whose values add up. The shapes are
the callables of this module (:class:`Gaussian`, :class:`DamBreak`, ...), so a scene built
from a file can be written back with :meth:`Scene.to_toml` and pickled for a sweep. A scene
built with a Python function (a lambda) cannot be written: build its fields from shapes.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import os
import pathlib
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ._core import ShallowSphError
from .layers import AbsorbingLayer

__all__ = [
    "SceneFileError",
    "SceneFile",
    "Shape",
    "Uniform",
    "Gaussian",
    "Sech2",
    "DamBreak",
    "Box",
    "Linear",
    "Cosine",
    "Pulses",
    "SHAPES",
    "shape",
    "load",
    "loads",
    "scene_from_toml",
    "dumps",
]


class SceneFileError(ShallowSphError, ValueError):
    """A scene file that is not valid TOML or does not follow the schema.

    The message names the offending key (``[scene] dx``, ``scene.eta[1].center``, ...) and says
    what is allowed there.
    """


AXES = ("x", "y")


# -- shapes -------------------------------------------------------------------------------
def _vector(where: str, value, dim: Optional[int] = None) -> np.ndarray:
    try:
        out = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneFileError(f"`{where}` must be a list of numbers, got {value!r}") from None
    if out.ndim == 0:
        out = out[None]
    if out.ndim != 1 or not np.all(np.isfinite(out)) or (dim is not None and len(out) != dim):
        need = f"{dim} " if dim is not None else ""
        raise SceneFileError(f"`{where}` must be a list of {need}finite numbers, got {value!r}")
    return out


def _number(where: str, value, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise SceneFileError(f"`{where}` must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or (positive and value <= 0):
        raise SceneFileError(
            f"`{where}` must be a finite number{' > 0' if positive else ''}, got {value}"
        )
    return value


def _value(where: str, value):
    """A field value: a number (scalar field) or a list of numbers (vector field)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(float(v) for v in _vector(where, value))
    return _number(where, value)


def _axis(where: str, axis) -> int:
    if axis in AXES:
        return AXES.index(axis)
    raise SceneFileError(f"`{where}` must be one of {AXES}, got {axis!r}")


class Shape:
    """A named initial-condition shape: a picklable callable ``p -> values``.

    ``p`` has shape ``(N, dim)``; the values have shape ``(N,)`` for a scalar field (depth,
    eta) or ``(N, k)`` when the amplitude is a list of ``k`` numbers (a velocity). Each
    subclass's parameters are its TOML keys; :meth:`to_dict` gives them back.
    """

    #: Name in scene files (``shape = "..."``).
    name = ""
    #: Keys that must be given and keys that may be given, with their defaults.
    required: tuple = ()
    optional: dict = {}
    #: The key that holds the (scalar or vector) value the profile multiplies.
    value_keys: tuple = ("amplitude",)

    def __init__(self, **params):
        where = params.pop("_where", self.name)
        allowed = list(self.required) + list(self.optional)
        for key in params:
            if key not in allowed:
                raise SceneFileError(
                    f"`{where}`: unknown key {key!r} for shape {self.name!r}; allowed: "
                    f"{', '.join(allowed)}"
                )
        for key in self.required:
            if key not in params:
                raise SceneFileError(
                    f"`{where}`: shape {self.name!r} needs `{key}` (keys: {', '.join(allowed)})"
                )
        self.params = {}
        for key in allowed:
            if key in params:
                self.params[key] = self._check(f"{where}.{key}", key, params[key])
            elif key in self.optional:
                self.params[key] = self.optional[key]

    def _check(self, where, key, value):
        if key in self.value_keys:
            return _value(where, value)
        if key == "axis":
            _axis(where, value)
            return value
        if key in ("center", "origin", "lo", "hi", "gradient"):
            return tuple(float(v) for v in _vector(where, value))
        if key == "width" and isinstance(value, (list, tuple)):
            w = _vector(where, value)
            if not np.all(w > 0):
                raise SceneFileError(f"`{where}` must be > 0, got {value!r}")
            return tuple(float(v) for v in w)
        return _number(where, value, positive=key in ("width", "wavelength"))

    def check_dim(self, dim: int, where: str) -> None:
        """Raises :class:`SceneFileError` if a point parameter does not have ``dim`` entries."""
        for key in ("center", "origin", "lo", "hi", "gradient"):
            if key in self.params and self.params[key] is not None and len(self.params[key]) != dim:
                raise SceneFileError(
                    f"`{where}.{key}` must have {dim} entries (the scene is {dim}D), got "
                    f"{list(self.params[key])}"
                )
        width = self.params.get("width")
        if isinstance(width, tuple) and len(width) not in (1, dim):
            raise SceneFileError(f"`{where}.width` must be a number or {dim} numbers, got {width}")
        if "axis" in self.params and AXES.index(self.params["axis"]) >= dim:
            raise SceneFileError(f"`{where}.axis` is {self.params['axis']!r} but the scene is 1D")

    def components(self) -> Optional[int]:
        """Number of vector components (None for a scalar field)."""
        sizes = {len(v) for k, v in self.params.items() if k in self.value_keys and isinstance(v, tuple)}
        if len(sizes) > 1:
            raise SceneFileError(
                f"`{self.name}`: {' and '.join(self.value_keys)} have different lengths"
            )
        return sizes.pop() if sizes else None

    def profile(self, p: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def __call__(self, p) -> np.ndarray:
        p = np.asarray(p, dtype=np.float64)
        f = self.profile(p)
        value = np.asarray(self.params[self.value_keys[0]], dtype=np.float64)
        return f[:, None] * value[None, :] if value.ndim else f * value

    def to_dict(self) -> dict:
        """The TOML table of this shape (``shape`` and its parameters)."""
        out = {"shape": self.name}
        for key, value in self.params.items():
            if value is None or (key in self.optional and _same(value, self.optional[key])):
                continue
            out[key] = list(value) if isinstance(value, tuple) else value
        return out

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items() if k != "shape")
        return f"{type(self).__name__}({args})"


def _same(a, b) -> bool:
    return (list(a) if isinstance(a, tuple) else a) == (list(b) if isinstance(b, tuple) else b)


class Uniform(Shape):
    """``value`` everywhere."""

    name = "uniform"
    required = ("value",)
    value_keys = ("value",)

    def profile(self, p):
        return np.ones(len(p))


class Gaussian(Shape):
    """``amplitude * exp(-sum(((p - center) / width)^2))``: a pulse (width per axis or one)."""

    name = "gaussian"
    required = ("center", "width", "amplitude")

    def profile(self, p):
        c = np.asarray(self.params["center"])
        w = np.asarray(self.params["width"], dtype=np.float64)
        return np.exp(-np.sum(((p - c) / w) ** 2, axis=1))


class Sech2(Shape):
    """``amplitude * sech^2((p[axis] - position) / width)``: a solitary hump, a line in 2D."""

    name = "sech2"
    required = ("position", "width", "amplitude")
    optional = {"axis": "x"}

    def profile(self, p):
        s = (p[:, AXES.index(self.params["axis"])] - self.params["position"]) / self.params["width"]
        return 1.0 / np.cosh(np.clip(s, -350, 350)) ** 2


class DamBreak(Shape):
    """``left`` where ``p[axis] < position``, ``right`` beyond: a dam break (a step).

    With ``smooth`` > 0 the step is ``tanh``-smoothed over that distance [m].
    """

    name = "dam_break"
    required = ("position", "left", "right")
    optional = {"axis": "x", "smooth": 0.0}
    value_keys = ("left", "right")

    def _check(self, where, key, value):
        if key == "smooth":
            value = _number(where, value)
            if value < 0:
                raise SceneFileError(f"`{where}` must be >= 0, got {value}")
            return value
        return super()._check(where, key, value)

    def __call__(self, p):
        p = np.asarray(p, dtype=np.float64)
        s = p[:, AXES.index(self.params["axis"])] - self.params["position"]
        smooth = self.params["smooth"]
        right = 0.5 * (1 + np.tanh(s / smooth)) if smooth > 0 else (s >= 0).astype(float)
        left_v = np.asarray(self.params["left"], dtype=np.float64)
        right_v = np.asarray(self.params["right"], dtype=np.float64)
        if left_v.ndim or right_v.ndim:
            left_v, right_v = np.broadcast_arrays(np.atleast_1d(left_v), np.atleast_1d(right_v))
            return (1 - right)[:, None] * left_v[None] + right[:, None] * right_v[None]
        return (1 - right) * left_v + right * right_v


class Box(Shape):
    """``value`` inside the box ``[lo, hi]``, ``outside`` elsewhere."""

    name = "box"
    required = ("lo", "hi", "value")
    optional = {"outside": 0.0}
    value_keys = ("value", "outside")

    def __call__(self, p):
        p = np.asarray(p, dtype=np.float64)
        inside = np.all((p >= np.asarray(self.params["lo"])) & (p <= np.asarray(self.params["hi"])), axis=1)
        value = np.asarray(self.params["value"], dtype=np.float64)
        outside = np.asarray(self.params["outside"], dtype=np.float64)
        if value.ndim or outside.ndim:
            value, outside = np.broadcast_arrays(np.atleast_1d(value), np.atleast_1d(outside))
            return np.where(inside[:, None], value[None], outside[None])
        return np.where(inside, value, outside)


class Linear(Shape):
    """``value + gradient . (p - origin)``: a sloping bed or a tilted surface."""

    name = "linear"
    required = ("value", "gradient")
    optional = {"origin": None}
    value_keys = ("value",)

    def _check(self, where, key, value):
        if key == "value":
            return _number(where, value)
        return super()._check(where, key, value)

    def __call__(self, p):
        p = np.asarray(p, dtype=np.float64)
        origin = self.params["origin"]
        origin = np.zeros(p.shape[1]) if origin is None else np.asarray(origin)
        return self.params["value"] + (p - origin) @ np.asarray(self.params["gradient"])


class Cosine(Shape):
    """``amplitude * cos(2 pi p[axis] / wavelength + phase)``: a standing or periodic wave."""

    name = "cosine"
    required = ("amplitude", "wavelength")
    optional = {"axis": "x", "phase": 0.0}

    def profile(self, p):
        k = 2 * math.pi / self.params["wavelength"]
        return np.cos(k * p[:, AXES.index(self.params["axis"])] + self.params["phase"])


#: Shape name -> class.
SHAPES = {cls.name: cls for cls in (Uniform, Gaussian, Sech2, DamBreak, Box, Linear, Cosine)}


class Pulses:
    """A list of shapes whose values add up (the scene file's ``[[scene.eta]]`` list)."""

    def __init__(self, shapes: Sequence[Shape]):
        self.shapes = list(shapes)
        for s in self.shapes:
            if not isinstance(s, Shape):
                raise TypeError(f"Pulses takes Shape objects, got {type(s).__name__}")

    def __call__(self, p):
        p = np.asarray(p, dtype=np.float64)
        out = self.shapes[0](p)
        for s in self.shapes[1:]:
            out = out + s(p)
        return out

    def check_dim(self, dim: int, where: str) -> None:
        for i, s in enumerate(self.shapes):
            s.check_dim(dim, f"{where}[{i}]")

    def __eq__(self, other) -> bool:
        return isinstance(other, Pulses) and self.shapes == other.shapes

    def __repr__(self) -> str:
        return f"Pulses({self.shapes!r})"


def shape(name: str, **params) -> Shape:
    """A named initial-condition shape, as a scene file's table would give it.

    Parameters
    ----------
    name : {"uniform", "gaussian", "sech2", "dam_break", "box", "linear", "cosine"}
        The shape.
    **params
        Its keys: ``uniform(value)``, ``gaussian(center, width, amplitude)``,
        ``sech2(position, width, amplitude, axis="x")``,
        ``dam_break(position, left, right, axis="x", smooth=0)``,
        ``box(lo, hi, value, outside=0)``, ``linear(value, gradient, origin=0)``,
        ``cosine(amplitude, wavelength, axis="x", phase=0)``. Amplitudes are numbers for
        depth and eta, lists of ``dim`` numbers for a velocity.

    Examples
    --------
    >>> import shallowsph as ss
    >>> eta = ss.shape("gaussian", center=[45.0], width=1.5, amplitude=0.01)
    >>> scene = ss.Scene(lo=(0.0,), hi=(60.0,), dx=0.1, eta=eta)
    >>> print(scene.to_toml().splitlines()[0])
    [scene]
    """
    if name not in SHAPES:
        raise SceneFileError(f"unknown shape {name!r}; allowed: {', '.join(SHAPES)}")
    return SHAPES[name](**params)


# -- schema -------------------------------------------------------------------------------
def _signature_keys(f) -> dict:
    """Parameter name -> default (inspect.Parameter.empty if required) of a callable."""
    out = {}
    for name, p in inspect.signature(f).parameters.items():
        if name == "self" or p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
            continue
        out[name] = p.default
    return out


def _scene_keys() -> dict:
    from .scene import Scene

    return _signature_keys(Scene.__init__)


def _layer_keys() -> dict:
    return _signature_keys(AbsorbingLayer.__init__)


def _simulation_keys() -> dict:
    from .simulation import Simulation

    keys = _signature_keys(Simulation.__init__)
    keys.pop("scene", None)
    return keys


#: Simulation options whose TOML spelling of None is the string "none".
NONE_STRING = ("switch",)
#: Keys of the [run] table.
RUN_KEYS = ("until", "every", "output", "plot", "gauges", "progress")
GAUGE_KEYS = ("points", "every", "names")
TABLES = ("scene", "simulation", "run")


def _unknown(where: str, keys, allowed) -> None:
    for key in keys:
        if key not in allowed:
            raise SceneFileError(
                f"`{where}`: unknown key {key!r}; allowed: {', '.join(allowed)}"
            )


def _field(where: str, value, dim: int, vector: bool):
    """A [scene] field (depth, eta, velocity) from its TOML value."""
    if isinstance(value, Mapping):
        s = _shape_table(where, value)
        _field_components(where, s, dim, vector)
        return s
    if isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
        shapes = [_shape_table(f"{where}[{i}]", v) for i, v in enumerate(value)]
        for i, s in enumerate(shapes):
            _field_components(f"{where}[{i}]", s, dim, vector)
        return Pulses(shapes)
    if vector and isinstance(value, list) and len(value) == dim:
        return Uniform(value=_value(where, value), _where=where)
    if not vector and isinstance(value, (int, float)) and not isinstance(value, bool):
        return _number(where, value)
    return _bad_field(where, value, dim, vector)


def _bad_field(where, value, dim, vector):
    what = f"a list of {dim} numbers" if vector else "a number"
    raise SceneFileError(
        f"`{where}` must be {what}, a shape table (shape = one of {', '.join(SHAPES)}) or a "
        f"list of shape tables, got {value!r}"
    )


def _field_components(where: str, s: Shape, dim: int, vector: bool) -> None:
    s.check_dim(dim, where)
    n = s.components()
    if vector and n != dim:
        raise SceneFileError(
            f"`{where}`: a velocity needs {dim}-component values "
            f"({', '.join(s.value_keys)} = [{', '.join(['...'] * dim)}]), got {s.to_dict()}"
        )
    if not vector and n is not None:
        raise SceneFileError(
            f"`{where}`: {', '.join(s.value_keys)} must be a number for a scalar field, "
            f"got {s.to_dict()}"
        )


def _shape_table(where: str, table: Mapping) -> Shape:
    if "shape" not in table:
        raise SceneFileError(
            f"`{where}` needs `shape`, one of {', '.join(SHAPES)}; got keys {list(table)}"
        )
    name = table["shape"]
    if name not in SHAPES:
        raise SceneFileError(
            f"`{where}.shape`: unknown shape {name!r}; allowed: {', '.join(SHAPES)}"
        )
    params = {k: v for k, v in table.items() if k != "shape"}
    return SHAPES[name](_where=where, **params)


def _layer(where: str, table: Mapping) -> AbsorbingLayer:
    keys = _layer_keys()
    _unknown(where, table, list(keys))
    if "width" not in table:
        raise SceneFileError(
            f"`{where}`: an absorbing layer needs `width` [m] (keys: {', '.join(keys)})"
        )
    try:
        return AbsorbingLayer(**table)
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"`{where}`: {exc}") from None


def _boundaries(where: str, table, sides) -> dict:
    from .scene import BOUNDARY_KINDS

    if not isinstance(table, Mapping):
        raise SceneFileError(
            f"`{where}` must be a table of side = kind, e.g. \"x+\" = \"wall\", got {table!r}"
        )
    out = {}
    for side, kind in table.items():
        if side not in sides:
            raise SceneFileError(
                f"`{where}`: unknown side {side!r}; sides are {', '.join(sides)} (quote them: "
                f"\"x+\" = ...)"
            )
        if isinstance(kind, Mapping):
            out[side] = _layer(f"{where}.{side}", kind)
        elif kind in BOUNDARY_KINDS:
            out[side] = kind
        else:
            raise SceneFileError(
                f"`{where}.{side}` must be one of {', '.join(map(repr, BOUNDARY_KINDS))} or an "
                f"absorbing-layer table such as {{ width = 3.0 }}, got {kind!r}"
            )
    return out


def _scene(table: Mapping):
    from .scene import SIDES, Scene

    if not isinstance(table, Mapping):
        raise SceneFileError(f"`scene` must be a table, got {table!r}")
    keys = _scene_keys()
    _unknown("scene", table, list(keys))
    for key in ("lo", "hi", "dx"):
        if key not in table:
            raise SceneFileError(f"`scene` needs `{key}` (keys: {', '.join(keys)})")
    lo = _vector("scene.lo", table["lo"])
    if len(lo) not in (1, 2):
        raise SceneFileError(f"`scene.lo` must have 1 or 2 entries (the dimension), got {list(lo)}")
    dim = len(lo)
    args = dict(table)
    args["lo"] = tuple(float(v) for v in lo)
    args["hi"] = tuple(float(v) for v in _vector("scene.hi", table["hi"], dim))
    if "depth" in args:
        args["depth"] = _field("scene.depth", args["depth"], dim, vector=False)
    if "eta" in args:
        args["eta"] = _field("scene.eta", args["eta"], dim, vector=False)
    if "velocity" in args:
        args["velocity"] = _field("scene.velocity", args["velocity"], dim, vector=True)
    sides = [s for axis in SIDES[:dim] for s in axis]
    if "boundaries" in args:
        args["boundaries"] = _boundaries("scene.boundaries", args["boundaries"], sides)
    try:
        return Scene(**args)
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"`scene`: {exc}") from None


def _simulation(table: Mapping) -> dict:
    if not isinstance(table, Mapping):
        raise SceneFileError(f"`simulation` must be a table, got {table!r}")
    keys = _simulation_keys()
    _unknown("simulation", table, list(keys))
    out = dict(table)
    for key in NONE_STRING:
        if out.get(key) == "none":
            out[key] = None
    return out


def _gauges(where: str, table, dim: int) -> dict:
    if isinstance(table, list):
        table = {"points": table}
    if not isinstance(table, Mapping):
        raise SceneFileError(f"`{where}` must be a table with `points`, got {table!r}")
    _unknown(where, table, GAUGE_KEYS)
    if "points" not in table:
        raise SceneFileError(f"`{where}` needs `points`, a list of [x] or [x, y] positions")
    try:
        points = np.array(table["points"], dtype=np.float64)
    except (TypeError, ValueError):
        points = None
    if points is not None and dim == 1 and points.ndim == 1:
        points = points[:, None]
    if points is None or points.ndim != 2 or points.shape[1] != dim or len(points) == 0:
        raise SceneFileError(
            f"`{where}.points` must be a list of {dim}-number positions, e.g. "
            f"{[[1.0] * dim, [2.0] * dim]}, got {table['points']!r}"
        )
    out = {"points": points}
    if "every" in table:
        out["every"] = _number(f"{where}.every", table["every"], positive=True)
    if "names" in table:
        names = table["names"]
        if not isinstance(names, list) or len(names) != len(points) or not all(isinstance(n, str) for n in names):
            raise SceneFileError(f"`{where}.names` must be a list of {len(points)} strings, got {names!r}")
        out["names"] = list(names)
    return out


def _run(table: Mapping, dim: int) -> dict:
    if not isinstance(table, Mapping):
        raise SceneFileError(f"`run` must be a table, got {table!r}")
    _unknown("run", table, RUN_KEYS)
    out = dict(table)
    for key in ("until", "every"):
        if key in out:
            out[key] = _number(f"run.{key}", out[key], positive=True)
    for key in ("output", "plot"):
        if key in out and not isinstance(out[key], str):
            raise SceneFileError(f"`run.{key}` must be a file name (a string), got {out[key]!r}")
    if "progress" in out and not isinstance(out["progress"], bool):
        raise SceneFileError(f"`run.progress` must be true or false, got {out['progress']!r}")
    if "gauges" in out:
        out["gauges"] = _gauges("run.gauges", out["gauges"], dim)
    return out


@dataclasses.dataclass
class SceneFile:
    """A parsed scene file.

    Attributes
    ----------
    scene : Scene
        The ``[scene]`` table, built.
    simulation : dict
        The ``[simulation]`` table: keyword arguments of :class:`~shallowsph.Simulation`.
    run : dict
        The ``[run]`` table: ``until``, ``every``, ``output``, ``plot``, ``progress`` and
        ``gauges`` (a dict with ``points`` (M, dim), optional ``every`` and ``names``).
    text : str
        The TOML text.
    path : pathlib.Path or None
        Where it was read from.
    """

    scene: Any
    simulation: dict
    run: dict
    text: str
    path: Optional[pathlib.Path] = None

    def make_simulation(self, **overrides):
        """A :class:`~shallowsph.Simulation` of the scene with the file's options."""
        from .simulation import Simulation

        try:
            return Simulation(self.scene, **{**self.simulation, **overrides})
        except (TypeError, ValueError) as exc:
            if isinstance(exc, SceneFileError):
                raise
            raise SceneFileError(f"`simulation`: {exc}") from None

    def make_gauges(self):
        """The ``[run.gauges]`` as :class:`~shallowsph.Gauges`, or None."""
        from .gauges import Gauges

        g = self.run.get("gauges")
        return None if g is None else Gauges(**g)


def _read(source) -> tuple:
    """(text, path) from a path or TOML text."""
    if isinstance(source, os.PathLike):
        path = pathlib.Path(source)
        return path.read_text(encoding="utf-8"), path
    if not isinstance(source, str):
        raise TypeError(f"expected a path or TOML text, got {type(source).__name__}")
    if "\n" not in source and "=" not in source:
        path = pathlib.Path(source)
        if not path.exists():
            raise FileNotFoundError(f"no scene file {source!r}")
        return path.read_text(encoding="utf-8"), path
    return source, None


def _tomllib():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        try:
            import tomli as tomllib
        except ImportError:
            raise ImportError("reading scene files on Python 3.10 needs tomli: pip install tomli") from None
    return tomllib


def loads(text: str, *, path=None) -> SceneFile:
    """Parses scene-file TOML text; see :func:`load`."""
    where = f"{path}: " if path else ""
    tomllib = _tomllib()
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneFileError(f"{where}invalid TOML: {exc}") from None
    try:
        _unknown("(top level)", doc, TABLES)
        if "scene" not in doc:
            raise SceneFileError("a scene file needs a [scene] table (with lo, hi and dx)")
        scene = _scene(doc["scene"])
        simulation = _simulation(doc.get("simulation", {}))
        run = _run(doc.get("run", {}), scene.dim)
    except SceneFileError as exc:
        if where:
            raise SceneFileError(f"{where}{exc}") from None
        raise
    return SceneFile(scene=scene, simulation=simulation, run=run, text=text,
                     path=None if path is None else pathlib.Path(path))


def load(source) -> SceneFile:
    """Reads a scene file: a path (str or PathLike) or TOML text.

    Returns
    -------
    SceneFile
        The scene, the Simulation options and the run settings.

    Raises
    ------
    SceneFileError
        If the text is not TOML or breaks the schema; the message names the key.
    """
    text, path = _read(source)
    return loads(text, path=path)


def scene_from_toml(source):
    """The :class:`~shallowsph.Scene` of a scene file (path or TOML text)."""
    return load(source).scene


# -- writing ------------------------------------------------------------------------------
def _field_toml(name: str, value):
    if value is None:
        return None
    if isinstance(value, Pulses):
        return [s.to_dict() for s in value.shapes]
    if isinstance(value, Uniform):
        v = value.params["value"]
        return list(v) if isinstance(v, tuple) else v
    if isinstance(value, Shape):
        return value.to_dict()
    if callable(value):
        raise SceneFileError(
            f"the scene's `{name}` is a Python function ({getattr(value, '__name__', value)!r}), "
            "which a scene file cannot hold; build it from shapes instead, e.g. "
            f"{name}=ss.shape('gaussian', center=[...], width=..., amplitude=...), or a "
            "number"
        )
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return float(value)
    raise SceneFileError(f"the scene's `{name}` ({value!r}) cannot be written to a scene file")


def _layer_toml(layer: AbsorbingLayer) -> dict:
    out = {}
    for key, default in _layer_keys().items():
        value = getattr(layer, key)
        if key != "width" and (value == default or (value is None and default is None)):
            continue
        if value is None:
            continue
        out[key] = list(value) if isinstance(value, tuple) else value
    return out


def scene_table(scene) -> dict:
    """The ``[scene]`` table of ``scene`` as a dict (what :func:`dumps` writes)."""
    if scene._particles is not None:
        raise SceneFileError(
            "a scene made by Scene.from_particles holds explicit particles, which a scene file "
            "cannot hold; scene files describe lattice scenes"
        )
    out = {"lo": list(scene.lo), "hi": list(scene.hi), "dx": scene.dx}
    for name in ("depth", "eta", "velocity"):
        value = _field_toml(name, getattr(scene, name))
        if value is not None:
            out[name] = value
    if scene.gravity != 9.81:
        out["gravity"] = scene.gravity
    if scene.corners != "sum":
        out["corners"] = scene.corners
    out["boundaries"] = {
        side: (_layer_toml(kind) if isinstance(kind, AbsorbingLayer) else kind)
        for side, kind in scene.boundaries.items()
    }
    return out


def simulation_table(simulation) -> dict:
    """The ``[simulation]`` table of a Simulation (its options) or of a dict of them."""
    from .simulation import Simulation

    if isinstance(simulation, Simulation):
        opts = dict(simulation.options, precision=simulation.precision)
        opts.pop("gravity", None)
    else:
        opts = dict(simulation)
    keys = _simulation_keys()
    out = {}
    for key, value in opts.items():
        if key not in keys:
            continue
        if value is None:
            if key in NONE_STRING:
                out[key] = "none"
            continue
        out[key] = value
    return out


def dumps(scene, *, simulation=None, run: Optional[Mapping] = None) -> str:
    """A scene file's TOML text for ``scene`` (and optionally Simulation options and a [run]).

    Parameters
    ----------
    scene : Scene
        Built from numbers and shapes (not Python functions).
    simulation : Simulation or dict, optional
        Written as the ``[simulation]`` table.
    run : dict, optional
        Written as the ``[run]`` table.

    Raises
    ------
    SceneFileError
        If a field of the scene is a Python function, or the scene holds explicit particles.
    """
    doc = {"scene": scene_table(scene)}
    if simulation is not None:
        doc["simulation"] = simulation_table(simulation)
    if run:
        run = dict(run)
        gauges = run.get("gauges")
        if gauges is not None:
            g = dict(gauges)
            g["points"] = np.asarray(g["points"], dtype=float).tolist()
            run["gauges"] = {k: v for k, v in g.items() if v is not None}
        doc["run"] = {k: v for k, v in run.items() if v is not None}
    return _toml(doc)


# A small TOML writer for the documents above (the standard library only reads TOML).
def _toml_key(key: str) -> str:
    if key and all(c.isalnum() or c == "_" for c in key):
        return key
    return _toml_str(key)


def _toml_str(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{out}"'


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _toml_str(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} to TOML")


def _is_table_list(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _toml(doc: Mapping, prefix: str = "") -> str:
    lines = []
    tables = []
    for key, value in doc.items():
        if isinstance(value, Mapping) and not prefix.endswith("boundaries."):
            tables.append((key, value))
        elif _is_table_list(value):
            tables.append((key, value))
        else:
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    out = "\n".join(lines)
    for key, value in tables:
        name = f"{prefix}{_toml_key(key)}"
        if isinstance(value, Mapping):
            body = _toml(value, prefix=name + ".")
            block = f"[{name}]\n{body}" if body else f"[{name}]"
        else:
            block = "\n\n".join(f"[[{name}]]\n{_toml(v, prefix=name + '.')}" for v in value)
        out = f"{out}\n\n{block}" if out else block
    return out + ("\n" if not prefix else "")
