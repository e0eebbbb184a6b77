"""Initial-condition shapes: named, picklable callables ``p -> values`` for a scene's fields.

The same library serves :class:`~shallowsph.Scene` built in Python
(``eta=ss.shape("gaussian", center=[45.0], width=1.5, amplitude=0.01)``) and scene files
(``[[scene.eta]]`` tables with ``shape = "gaussian"``): a shape's parameters are its TOML keys
and :meth:`Shape.to_dict` gives them back, so a scene built from shapes and numbers can be
written to TOML (:meth:`Scene.to_toml <shallowsph.Scene.to_toml>`) and read back unchanged.
Bad parameters raise :class:`~shallowsph.SceneFileError` naming the key.
"""

from __future__ import annotations

import math
import reprlib
from typing import Optional, Sequence

import numpy as np

from ._checks import is_number, number
from .errors import SceneFileError

__all__ = [
    "Shape",
    "Uniform",
    "Gaussian",
    "Sech2",
    "DamBreak",
    "Box",
    "Linear",
    "Paraboloid",
    "Cosine",
    "Pulses",
    "SHAPES",
    "shape",
    "from_table",
]

#: Axis names, as a shape's ``axis`` key spells them.
AXES = ("x", "y")


def _vector(where: str, value, dim: Optional[int] = None) -> np.ndarray:
    items = value.tolist() if isinstance(value, np.ndarray) else value
    items = list(items) if isinstance(items, (list, tuple)) else [items]
    if not all(is_number(v) for v in items):
        raise SceneFileError(f"`{where}` must be a list of numbers, got {reprlib.repr(value)}")
    try:
        out = np.array(items, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise SceneFileError(f"`{where}` must be a list of finite numbers, got "
                             f"{reprlib.repr(value)}") from None
    if out.ndim == 0:
        out = out[None]
    if out.ndim != 1 or not np.all(np.isfinite(out)) or (dim is not None and len(out) != dim):
        need = f"{dim} " if dim is not None else ""
        raise SceneFileError(f"`{where}` must be a list of {need}finite numbers, got "
                             f"{reprlib.repr(value)}")
    return out


def _number(where: str, value, *, positive: bool = False) -> float:
    return number(where, value, low=0.0 if positive else None, low_open=True,
                  error=SceneFileError)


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
            return number(where, value, low=0.0, error=SceneFileError)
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
    """``value + gradient . (p - origin)``: a sloping bed or a tilted surface, clipped to
    ``[min, max]`` where those are given (a plane beach off a flat bottom:
    ``min`` = the bottom)."""

    name = "linear"
    required = ("value", "gradient")
    optional = {"origin": None, "min": None, "max": None}
    value_keys = ("value",)

    def _check(self, where, key, value):
        if key in ("value", "min", "max"):
            return _number(where, value)
        return super()._check(where, key, value)

    def __call__(self, p):
        p = np.asarray(p, dtype=np.float64)
        origin = self.params["origin"]
        origin = np.zeros(p.shape[1]) if origin is None else np.asarray(origin)
        values = self.params["value"] + (p - origin) @ np.asarray(self.params["gradient"])
        low, high = self.params.get("min"), self.params.get("max")
        if low is not None or high is not None:
            values = np.clip(values, low, high)
        return values


class Paraboloid(Shape):
    """``value + curvature |p - center|^2``: a parabolic bowl (Thacker's basin) or a curved
    surface; ``curvature`` [1/m] > 0 opens upwards."""

    name = "paraboloid"
    required = ("value", "curvature")
    optional = {"center": None}
    value_keys = ("value",)

    def _check(self, where, key, value):
        if key in ("value", "curvature"):
            return _number(where, value)
        return super()._check(where, key, value)

    def __call__(self, p):
        p = np.asarray(p, dtype=np.float64)
        center = self.params["center"]
        center = np.zeros(p.shape[1]) if center is None else np.asarray(center)
        return self.params["value"] + self.params["curvature"] * np.sum((p - center) ** 2, axis=1)


class Cosine(Shape):
    """``amplitude * cos(2 pi p[axis] / wavelength + phase)``: a standing or periodic wave."""

    name = "cosine"
    required = ("amplitude", "wavelength")
    optional = {"axis": "x", "phase": 0.0}

    def profile(self, p):
        k = 2 * math.pi / self.params["wavelength"]
        return np.cos(k * p[:, AXES.index(self.params["axis"])] + self.params["phase"])


#: Shape name -> class.
SHAPES = {cls.name: cls for cls in (Uniform, Gaussian, Sech2, DamBreak, Box, Linear, Paraboloid,
                                     Cosine)}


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
    name : {"uniform", "gaussian", "sech2", "dam_break", "box", "linear", "paraboloid", "cosine"}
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


def from_table(where: str, table) -> Shape:
    """The shape of a scene file's table (``shape = "..."`` and its keys); errors name
    ``where``, the table's place in the file."""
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
