"""Checkpoints: save a simulation to a file and resume it bitwise identically."""

from __future__ import annotations

import io
import json
import math
import os
import pathlib
import tempfile
import zipfile
from typing import Optional

import numpy as np

from . import _checks
from ._core import CoreSimulation, __version__
from .errors import CheckpointError, ShallowSphError
from .layers import AbsorbingLayer
from .options import check_threads, core_arguments, core_layout, core_options
from .scene import Scene

__all__ = ["CheckpointError", "save", "load", "read", "to_bytes", "FORMAT", "VERSION"]

FORMAT = "shallowsph-checkpoint"
#: 2 stores the scene's core layout (options.core_layout) and the preset; 1 stored the core's
#: positional arguments, and is still read.
VERSION = 2
READS = (1, 2)


def save(sim, path) -> pathlib.Path:
    """Writes ``sim`` to ``path`` atomically (a temporary file in the same folder, then a
    rename), so a crash mid-write never leaves a half-written checkpoint under ``path``."""
    path = pathlib.Path(path)
    data = to_bytes(sim, f"to {str(path)!r}")
    folder = path.parent if str(path.parent) else pathlib.Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def to_bytes(sim, where: str = "") -> bytes:
    """The checkpoint of ``sim`` as the bytes :func:`save` writes (pickling uses them)."""
    if sim._diverged is not None:
        raise CheckpointError(
            f"not saving {where}: this simulation was made with rollback=False and "
            f"its run diverged ({sim._diverged}), so it holds the diverged state, which no "
            "run can resume; keep the rollback copy (the default) to save the last good state"
        )
    scene = sim.scene
    data = sim._sim.checkpoint()
    boundaries = {
        side: ({"absorbing_layer": _layer_data(kind)} if isinstance(kind, AbsorbingLayer) else kind)
        for side, kind in scene.boundaries.items()
    }
    meta = dict(
        format=FORMAT,
        version=VERSION,
        package=__version__,
        precision=sim.precision,
        dim=sim.dim,
        layout=sim._layout,
        preset=sim.preset,
        user_options=sim.user_options,
        scene=dict(lo=scene.lo, hi=scene.hi, dx=scene.dx, gravity=scene.gravity,
                   corners=scene.corners, boundaries=boundaries,
                   depth=scene.depth if isinstance(scene.depth, (int, float)) else None,
                   particles=scene.n_particles),
        time=data["time"],
        steps=data["steps"],
        initial_diagnostics=_plain(sim.initial_diagnostics),
    )
    arrays = {k: v for k, v in data.items() if isinstance(v, np.ndarray)}
    meta["scalars"] = {k: v for k, v in data.items() if not isinstance(v, np.ndarray)}
    arrays["still_depth"] = sim._still_depth
    terrain = scene.terrain(sim.user_options["smoothing"]) or {}
    meta["terrain"] = {}
    if terrain.get("max_smoothing") is not None:
        meta["terrain"]["max_smoothing"] = terrain["max_smoothing"]
    for name in ("bed", "manning"):
        raster = terrain.get(name)
        if raster is not None:
            origin, spacing, shape, values = raster
            meta["terrain"][name] = dict(origin=list(origin), spacing=list(spacing),
                                         shape=[int(n) for n in shape])
            arrays[f"terrain_{name}"] = np.ascontiguousarray(values, dtype=np.float64)
    meta["scene"]["level"] = scene.level
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8), **arrays)
    return buffer.getvalue()


def _plain(d):
    if d is None:
        return None
    return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}


#: The arrays a checkpoint holds besides the core's.
OWN_ARRAYS = ("meta", "still_depth", "terrain_bed", "terrain_manning")


def _corrupt(path, why: str) -> CheckpointError:
    return CheckpointError(
        f"{str(path)!r} is not a readable shallowsph checkpoint (truncated or corrupt?): {why}"
    )


def _arrays(path, source) -> dict:
    """The arrays of the ``.npz`` archive ``source`` (a file object) read from ``path``, each
    header checked before its array is allocated: a dtype without objects, and no more bytes
    than the archive member holds (a flipped bit in a header once claimed a 1.46 TiB array)."""
    if source.read(6) == b"\x93NUMPY":
        raise CheckpointError(
            f"{str(path)!r} is a single NumPy array (.npy), not a checkpoint: those are "
            "written by Simulation.save (an .npz archive with metadata)"
        )
    source.seek(0)
    arrays = {}
    with zipfile.ZipFile(source) as archive:
        for info in archive.infolist():
            name = info.filename
            if not name.endswith(".npy"):
                raise _corrupt(path, f"unexpected member {name!r}")
            member = io.BytesIO(archive.read(info))  # whole, so that its CRC is checked
            version = np.lib.format.read_magic(member)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(member)
            else:
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(member)
            if dtype.hasobject:
                raise _corrupt(path, f"{name!r} holds Python objects")
            nbytes = math.prod(shape) * dtype.itemsize
            size = len(member.getbuffer()) - member.tell()
            if nbytes != size:
                raise _corrupt(path, f"{name!r} claims {shape} of {dtype} ({nbytes:,} bytes) "
                                     f"in {size:,} bytes")
            member.seek(0)
            arrays[name[: -len(".npy")]] = np.lib.format.read_array(member, allow_pickle=False)
    return arrays


def read(path, data: Optional[bytes] = None):
    """The metadata and arrays of a checkpoint file (or of its bytes ``data``, with ``path``
    the name to give in messages), checked."""
    try:
        if data is not None:
            arrays = _arrays(path, io.BytesIO(data))
        else:
            path = pathlib.Path(path)
            if not path.is_file():
                raise CheckpointError(f"no checkpoint file at {str(path)!r}")
            with open(path, "rb") as f:
                arrays = _arrays(path, f)
    except CheckpointError:
        raise
    except Exception as exc:  # a damaged zip or npy header raises about anything (zipfile's
        # BadZipFile, NotImplementedError for a "version", RuntimeError for "encrypted",
        # numpy's ValueError or tokenize.TokenError, EOFError, OSError ...): all mean corrupt
        raise _corrupt(path, f"{type(exc).__name__}: {exc}") from exc
    if "meta" not in arrays:
        raise CheckpointError(f"{str(path)!r} is not a shallowsph checkpoint (no metadata)")
    try:
        meta = json.loads(arrays.pop("meta").tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{str(path)!r} has corrupt metadata: {exc}") from exc
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{str(path)!r} is not a shallowsph checkpoint")
    if meta.get("version") not in READS:
        raise CheckpointError(
            f"{str(path)!r} is checkpoint format version {meta.get('version')}; this shallowsph "
            f"({__version__}) reads versions {', '.join(map(str, READS))}"
        )
    try:
        if meta["version"] == 1:
            meta = _from_version_1(meta)
        _check_meta(meta, arrays)
    except CheckpointError as exc:
        raise CheckpointError(f"{str(path)!r}: {exc}") from None
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        raise CheckpointError(f"{str(path)!r} has corrupt metadata: {type(exc).__name__}: "
                              f"{exc}") from exc
    return meta, arrays


def _check_meta(meta: dict, arrays: dict) -> None:
    """The metadata's keys and the state's scalars and arrays, as far as Python knows them
    (the core's restore checks the particle state itself)."""
    for key in ("precision", "dim", "layout", "preset", "user_options", "scene", "scalars"):
        if key not in meta:
            raise CheckpointError(f"the metadata has no `{key}`")
    if "still_depth" not in arrays:
        raise CheckpointError("the arrays have no `still_depth`")
    scalars = meta["scalars"]
    time = scalars.get("time")
    if not _checks.is_number(time) or not (math.isfinite(time) and time >= 0):
        raise CheckpointError(f"the time must be a finite number >= 0, got {time!r}")
    steps = scalars.get("steps")
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 0:
        raise CheckpointError(f"the step count must be a whole number >= 0, got {steps!r}")
    for key, value in scalars.items():
        if not _checks.is_number(value) or not math.isfinite(value):
            raise CheckpointError(f"the scalar `{key}` must be a finite number, got {value!r}")
    n = len(arrays["still_depth"])
    for key in ("x", "v", "depth"):
        if key in arrays and len(arrays[key]) != n:
            raise CheckpointError(f"`{key}` has {len(arrays[key])} particles, `still_depth` {n}")
    if meta["dim"] not in (1, 2) or arrays.get("x", np.empty((0, meta["dim"]))).shape[1:] != (
            meta["dim"],):
        raise CheckpointError(f"the positions are not those of a {meta['dim']}D run")


def _from_version_1(meta: dict) -> dict:
    """Version 1 stored the core's arguments: (lo, hi, sides, absorbing tuple)."""
    core = meta.pop("core")
    absorbing = core["absorbing"] or [None, meta["scene"]["corners"], None, None, None, None]
    layers, corners, lo, hi, split, tangential = absorbing
    meta["layout"] = dict(box_lo=core["lo"], box_hi=core["hi"], sides=core["sides"],
                          layers=layers, corners=corners, lo=lo, hi=hi, split=split,
                          tangential=tangential)
    meta.setdefault("preset", None)
    return meta


def _terrain(meta: dict, arrays: dict) -> Optional[dict]:
    """The rasters the run was made with (taken out of ``arrays``), as the core takes them."""
    stored = meta.get("terrain") or {}
    terrain = {}
    for name in ("bed", "manning"):
        values = arrays.pop(f"terrain_{name}", None)
        if name in stored:
            if values is None:
                raise CheckpointError(f"the checkpoint's {name} raster is missing")
            r = stored[name]
            terrain[name] = (r["origin"], r["spacing"], r["shape"], values)
    if terrain and "max_smoothing" in stored:
        terrain["max_smoothing"] = float(stored["max_smoothing"])
    return terrain or None


def _bathymetry(raster) -> "Bathymetry":
    """A stored raster (origin, spacing, shape, values) as a Bathymetry."""
    from .terrain import Bathymetry

    origin, spacing, shape, values = raster
    axes = [o + d * np.arange(n) for o, d, n in zip(origin, spacing, shape)]
    if len(axes) == 1:
        if shape[0] == 1:  # a uniform value
            return float(values[0])
        return Bathymetry(x=axes[0], elevation=values)
    if shape == [1, 1]:
        return float(values[0])
    return Bathymetry(x=axes[0], y=axes[1], elevation=np.reshape(values, (shape[1], shape[0])))


def _layer_data(layer: AbsorbingLayer) -> dict:
    """A layer as JSON data (its wave as the wave's dict)."""
    from .waves import _Wave

    data = dict(vars(layer))
    wave = data.get("incident")
    if isinstance(wave, _Wave):
        data["incident"] = wave.to_dict()
    elif wave is not None:  # a function: its name only, the scene must come with the load
        data["incident"] = {"kind": "callable", "name": getattr(wave, "__qualname__", repr(wave))}
    return data


def _layer(data: dict) -> AbsorbingLayer:
    """The layer of :func:`_layer_data`."""
    from .waves import from_dict

    data = dict(data)
    wave = data.get("incident")
    if wave is not None and wave.get("kind") == "callable":
        raise CheckpointError(
            f"this checkpoint's scene has a layer that generates its wave from the Python "
            f"function {wave.get('name')!r}, which a checkpoint cannot hold: load it with "
            "`scene=` the scene it was made with"
        )
    if wave is not None:
        data["incident"] = from_dict(wave)
    return AbsorbingLayer(**data)


def _scene(s: dict, terrain: Optional[dict] = None) -> Scene:
    """The scene stored in a checkpoint's metadata (its depth only if it was a number)."""
    boundaries = {
        side: (_layer(kind["absorbing_layer"]) if isinstance(kind, dict) else kind)
        for side, kind in s["boundaries"].items()
    }
    terrain = terrain or {}
    if terrain.get("bed") is not None:
        from .terrain import Manning

        friction = terrain.get("manning")
        return Scene(lo=tuple(s["lo"]), hi=tuple(s["hi"]), dx=s["dx"],
                     bed=_bathymetry(terrain["bed"]), level=s.get("level") or 0.0,
                     friction=None if friction is None else Manning(_bathymetry(friction)),
                     boundaries=boundaries, gravity=s["gravity"], corners=s["corners"])
    depth = s["depth"] if s["depth"] is not None else 1.0
    scene = Scene(lo=tuple(s["lo"]), hi=tuple(s["hi"]), dx=s["dx"], depth=depth,
                  boundaries=boundaries, gravity=s["gravity"], corners=s["corners"])
    if terrain.get("manning") is not None:
        from .terrain import Manning

        scene.friction = Manning(_bathymetry(terrain["manning"]))
        scene._manning_raster = terrain["manning"]
    if s["depth"] is None:
        scene.depth = _unknown_depth
    return scene


def load(cls, path, scene=None, data: Optional[bytes] = None, threads="saved"):
    """Resumes the simulation saved at ``path`` (or in the bytes ``data``) as a ``cls`` (see
    :meth:`Simulation.load`), on the saved run's worker threads unless ``threads`` is given."""
    saved_threads = isinstance(threads, str) and threads == "saved"
    if not saved_threads:
        threads = check_threads(threads)
    meta, arrays = read(path, data)
    layout = meta["layout"]
    n = len(arrays["still_depth"])
    terrain = _terrain(meta, arrays)
    if scene is None:
        scene = _scene(meta["scene"], terrain)
    elif not isinstance(scene, Scene):
        raise TypeError(f"`scene` must be a shallowsph.Scene or None, got {type(scene).__name__}")
    elif scene.dim != meta["dim"] or scene.n_particles != meta["scene"].get("particles", n):
        # A run that split particles (split_spacing) holds more than its scene placed.
        started = meta["scene"].get("particles", n)
        split = "" if started == n else f" (it started with {started})"
        raise CheckpointError(
            f"`scene` is not the one {str(path)!r} was made with: the checkpoint holds a "
            f"{meta['dim']}D run of {n} particles{split}, the scene has {scene.dim}D and "
            f"{scene.n_particles} particles"
        )
    elif (json.loads(json.dumps(core_layout(scene))) != layout
          or scene.gravity != meta["scene"]["gravity"]):
        raise CheckpointError(
            f"`scene` is not the one {str(path)!r} was made with (its box, sides, layers or "
            "gravity differ)"
        )
    still = arrays.pop("still_depth")
    # Written before the layers' drift sink: no memory of it yet (the core starts it at 0).
    arrays.setdefault("drift", np.empty((0, meta["dim"]), dtype=arrays["x"].dtype))
    data = dict(arrays, **meta["scalars"])
    # A checkpoint written before the layers refilled by default ran without it.
    # Checkpoints from before an option existed ran without it.
    resolved = {"layer_split_spacing": None, "shifting": 0.0, "overlap": 0.0,
                **meta["user_options"]}
    if not saved_threads:
        resolved["threads"] = threads
    options = core_options(resolved, meta["scene"]["gravity"], meta["scene"]["dx"])
    try:
        core = CoreSimulation.restore(data=data, terrain=terrain,
                                      fields=scene.wave_fields() or None,
                                      **core_arguments(layout, options, meta["precision"]))
    except (ValueError, TypeError) as exc:
        raise CheckpointError(f"{str(path)!r} does not hold a consistent state: {exc}") from exc
    initial = meta.get("initial_diagnostics")
    if initial is not None and "momentum" in initial:
        initial["momentum"] = np.asarray(initial["momentum"])
    return cls._from_core(scene, resolved, meta["preset"], layout, core, still, initial)


def _unknown_depth(points):
    raise ShallowSphError(
        "the still-water depth of this checkpoint's scene was a Python function, which a "
        "checkpoint cannot store; pass the scene: Simulation.load(path, scene=...)"
    )
