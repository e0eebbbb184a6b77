"""Scene files' TOML: the three tables read into constructor arguments, and written back.

:mod:`shallowsph.scenefile` documents the schema; this module holds it, below
:class:`~shallowsph.Scene` (whose ``from_toml``/``to_toml`` use it, passing the class) and
below :mod:`shallowsph.scenefile` (which adds the Simulation and Gauges the file describes).
Every error is a :class:`~shallowsph.SceneFileError` that names the key.
"""

from __future__ import annotations

import inspect
import math
import os
import pathlib
import reprlib
from typing import Mapping, Optional

import numpy as np

from ._checks import is_number
from .errors import SceneFileError
from .layers import BOUNDARY_KINDS, SIDES, AbsorbingLayer
from .options import NAMES, NONE_STRING, DEFAULTS
from .shapes import SHAPES, Pulses, Shape, Uniform, from_table, _number, _value, _vector

# -- schema -------------------------------------------------------------------------------
def _signature_keys(f) -> dict:
    """Parameter name -> default (inspect.Parameter.empty if required) of a callable."""
    out = {}
    for name, p in inspect.signature(f).parameters.items():
        if name == "self" or p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
            continue
        out[name] = p.default
    return out


def _scene_keys(scene_class) -> dict:
    return _signature_keys(scene_class.__init__)


def _layer_keys() -> dict:
    return _signature_keys(AbsorbingLayer.__init__)


#: Keys of the [run] table.
RUN_KEYS = ("until", "every", "output", "plot", "gauges", "progress")
GAUGE_KEYS = ("points", "every", "names")
TABLES = ("scene", "simulation", "run")


def _short(value) -> str:
    """``repr(value)``, shortened for a message (a 400-digit number, a long list)."""
    return _SHORT.repr(value)


_SHORT = reprlib.Repr()
_SHORT.maxlong = _SHORT.maxstring = _SHORT.maxother = 40


def _unknown(where: str, keys, allowed) -> None:
    for key in keys:
        if key not in allowed:
            raise SceneFileError(
                f"`{where}`: unknown key {key!r}; allowed: {', '.join(allowed)}"
            )


def _field(where: str, value, dim: int, vector: bool):
    """A [scene] field (depth, eta, velocity) from its TOML value."""
    if isinstance(value, Mapping):
        s = from_table(where, value)
        _field_components(where, s, dim, vector)
        return s
    if isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
        shapes = [from_table(f"{where}[{i}]", v) for i, v in enumerate(value)]
        for i, s in enumerate(shapes):
            _field_components(f"{where}[{i}]", s, dim, vector)
        return Pulses(shapes)
    if vector and isinstance(value, list) and len(value) == dim:
        return Uniform(value=_value(where, value), _where=where)
    if not vector and is_number(value):
        return _number(where, value)
    return _bad_field(where, value, dim, vector)


def _bed(where: str, value, dim: int, path=None):
    """A bed (or a gridded roughness): a number, a shape, or a raster read from a NetCDF file,
    ``{file = "dem.nc", variable = "z"}`` (the file relative to the scene file's folder)."""
    if isinstance(value, Mapping) and "file" in value:
        _unknown(where, value, ("file", "variable", "x", "y"))
        if "variable" not in value:
            raise SceneFileError(f"`{where}` names a file; it also needs `variable`, the name of "
                                 "the raster in it")
        from .terrain import Bathymetry

        file = value["file"]
        if path is not None and not os.path.isabs(file):
            file = os.path.join(os.path.dirname(os.fspath(path)), file)
        try:
            return Bathymetry.from_netcdf(file, value["variable"], x=value.get("x", "x"),
                                          y=value.get("y", "y"))
        except (OSError, ValueError, TypeError) as exc:
            raise SceneFileError(f"`{where}`: {exc}") from None
    return _field(where, value, dim, vector=False)


def _friction(where: str, value, dim: int, path=None):
    """``{manning = n}`` with n a number, a shape or a raster file (as :func:`_bed`)."""
    from .terrain import Manning

    if not isinstance(value, Mapping) or set(value) != {"manning"}:
        raise SceneFileError(f"`{where}` must be a table {{manning = n}} (n in s/m^(1/3)), got "
                             f"{_short(value)}")
    try:
        return Manning(_bed(f"{where}.manning", value["manning"], dim, path))
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"`{where}`: {exc}") from None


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


def _layer(where: str, table: Mapping) -> AbsorbingLayer:
    keys = _layer_keys()
    _unknown(where, table, list(keys))
    if "width" not in table:
        raise SceneFileError(
            f"`{where}`: an absorbing layer needs `width` [m] (keys: {', '.join(keys)})"
        )
    try:
        table = dict(table)
        if isinstance(table.get("incident"), Mapping):
            from .waves import from_dict

            table["incident"] = from_dict(table["incident"])
        return AbsorbingLayer(**table)
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"`{where}`: {exc}") from None


def _boundaries(where: str, table, sides) -> dict:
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


def _scene(table: Mapping, scene_class, path=None):
    if not isinstance(table, Mapping):
        raise SceneFileError(f"`scene` must be a table, got {table!r}")
    keys = _scene_keys(scene_class)
    _unknown("scene", table, list(keys))
    for key in ("lo", "hi", "dx"):
        if key not in table:
            raise SceneFileError(f"`scene` needs `{key}` (keys: {', '.join(keys)})")
    for key in ("lo", "hi"):
        if not isinstance(table[key], list):
            raise SceneFileError(
                f"`scene.{key}` must be a list of 1 or 2 numbers (one per axis: [0.0] in 1D, "
                f"[0.0, 0.0] in 2D), got {_short(table[key])}"
            )
    lo = _vector("scene.lo", table["lo"])
    if len(lo) not in (1, 2):
        raise SceneFileError(f"`scene.lo` must have 1 or 2 entries (the dimension), got {list(lo)}")
    dim = len(lo)
    hi = _vector("scene.hi", table["hi"])
    if len(hi) != dim:
        raise SceneFileError(
            f"`scene.lo` has {dim} entr{'y' if dim == 1 else 'ies'} and `scene.hi` {len(hi)}: "
            "both need one per axis"
        )
    args = dict(table)
    args["lo"] = tuple(float(v) for v in lo)
    args["hi"] = tuple(float(v) for v in hi)
    if "depth" in args:
        args["depth"] = _field("scene.depth", args["depth"], dim, vector=False)
    if "eta" in args:
        args["eta"] = _field("scene.eta", args["eta"], dim, vector=False)
    if "velocity" in args:
        args["velocity"] = _field("scene.velocity", args["velocity"], dim, vector=True)
    if "bed" in args:
        args["bed"] = _bed("scene.bed", args["bed"], dim, path)
    if "level" in args:
        args["level"] = _number("scene.level", args["level"])
    if "friction" in args:
        args["friction"] = _friction("scene.friction", args["friction"], dim, path)
    sides = [s for axis in SIDES[:dim] for s in axis]
    if "boundaries" in args:
        args["boundaries"] = _boundaries("scene.boundaries", args["boundaries"], sides)
    try:
        return scene_class(**args)
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"`scene`: {exc}") from None


def _simulation(table: Mapping) -> dict:
    if not isinstance(table, Mapping):
        raise SceneFileError(f"`simulation` must be a table, got {table!r}")
    _unknown("simulation", table, NAMES)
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


def _read_file(path: pathlib.Path) -> str:
    if not path.exists():
        raise FileNotFoundError(f"no scene file {str(path)!r}")
    if path.is_dir():
        raise SceneFileError(f"{path}: is a folder, not a scene file")
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise SceneFileError(
            f"{path}: not a text (UTF-8) file, so not a TOML scene file: byte {exc.start} is "
            f"{exc.object[exc.start:exc.start + 1]!r}"
        ) from None


def read_source(source) -> tuple:
    """(text, path) from a path or TOML text. A string is a path if it has no newline and
    either has no ``=`` or names an existing file (``"runs/a=b/scene.toml"``), or ends in
    ``.toml``."""
    if isinstance(source, os.PathLike):
        path = pathlib.Path(source)
        return _read_file(path), path
    if not isinstance(source, str):
        raise TypeError(f"expected a path or TOML text, got {type(source).__name__}")
    if "\n" not in source and ("=" not in source or source.strip().endswith(".toml")
                               or os.path.isfile(source)):
        path = pathlib.Path(source)
        return _read_file(path), path
    return source, None


def parse_value(text: str):
    """A TOML value from its text (``0.05``, ``[1.0]``, ``"wall"``, ``{ width = 3.0 }``); a
    bare word that is not TOML is that string (``cubic_spline``)."""
    tomllib = _tomllib()
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        return text


def _override(doc: dict, key: str, value) -> None:
    """Sets the dotted ``key`` of ``doc`` to ``value`` (tables made as needed; a numeric
    part indexes a list)."""
    parts = key.split(".")
    node = doc
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise SceneFileError(f"override `{key}`: `{'.'.join(parts[:i])}` is a list of "
                                     f"{len(node)}; index it with 0 to {len(node) - 1}")
            part = int(part)
        elif not isinstance(node, dict):
            raise SceneFileError(f"override `{key}`: `{'.'.join(parts[:i])}` is "
                                 f"{node!r}, not a table")
        if last:
            node[part] = value
        else:
            if isinstance(node, dict) and part not in node:
                node[part] = {}
            node = node[part]


def _load_toml(text: str, where: str) -> dict:
    tomllib = _tomllib()
    try:
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError) as exc:  # ValueError: an integer of more
        # digits than Python converts (4300)
        raise SceneFileError(f"{where}invalid TOML: {exc}") from None
    except RecursionError:
        raise SceneFileError(f"{where}invalid scene file: arrays or tables nested too deeply "
                             "to read") from None


def _tomllib():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        try:
            import tomli as tomllib
        except ImportError:
            raise ImportError("reading scene files on Python 3.10 needs tomli: pip install tomli") from None
    return tomllib


def read(text: str, scene_class, *, path=None, overrides=None) -> tuple:
    """Parses scene-file TOML text into ``(scene, simulation, run)``: the scene built with
    ``scene_class`` (:class:`~shallowsph.Scene`), the ``[simulation]`` keyword arguments and the
    ``[run]`` table, each checked against the schema, after the dotted-key ``overrides``
    (``{"scene.dx": 0.05}``) are set. Errors name ``path`` when given."""
    where = f"{path}: " if path else ""
    doc = _load_toml(text, where)
    try:
        for key, value in (overrides or {}).items():
            _override(doc, key, value)
        _unknown("(top level)", doc, TABLES)
        if "scene" not in doc:
            raise SceneFileError("a scene file needs a [scene] table (with lo, hi and dx)")
        scene = _scene(doc["scene"], scene_class, path)
        simulation = _simulation(doc.get("simulation", {}))
        run = _run(doc.get("run", {}), scene.dim)
    except SceneFileError as exc:
        if where:
            raise SceneFileError(f"{where}{exc}") from None
        raise
    return scene, simulation, run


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
    if is_number(value):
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
        if key == "incident":
            if not hasattr(value, "to_dict"):
                raise SceneFileError(
                    f"a layer's incident wave given as a function ({value!r}) cannot be written "
                    "to a scene file; scene files hold RegularWave and IrregularWave tables"
                )
            value = value.to_dict()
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
    if scene.bed is not None:
        out.pop("depth", None)
        out["bed"] = _ground_toml("bed", scene.bed)
        out["level"] = scene.level
    if scene.friction is not None:
        out["friction"] = {"manning": _ground_toml("friction", scene.friction.n)}
    if scene.gravity != 9.81:
        out["gravity"] = scene.gravity
    if scene.corners != "sum":
        out["corners"] = scene.corners
    out["boundaries"] = {
        side: (_layer_toml(kind) if isinstance(kind, AbsorbingLayer) else kind)
        for side, kind in scene.boundaries.items()
    }
    return out


def _ground_toml(name: str, value):
    """A bed or roughness as TOML: a number or a shape (a raster or function cannot be)."""
    from .terrain import Bathymetry

    if isinstance(value, Bathymetry):
        raise SceneFileError(
            f"`{name}` is a raster, which a scene file refers to by its NetCDF file "
            "({file = ..., variable = ...}) and cannot hold itself; write the scene file by hand"
        )
    out = _field_toml(name, value)
    if out is None:
        raise SceneFileError(f"`{name}` is a Python function; scene files hold numbers and "
                             "shapes (ss.shape)")
    return out


def simulation_table(simulation) -> dict:
    """The ``[simulation]`` table of a Simulation (its options) or of a dict of them."""
    opts = getattr(simulation, "user_options", simulation)
    out = {}
    for key, value in dict(opts).items():
        if key not in DEFAULTS:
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
