"""Checkpoints: save a simulation to a file and resume it bitwise identically."""

from __future__ import annotations

import io
import json
import os
import pathlib
import tempfile
import zipfile

import numpy as np

from ._core import CoreSimulation, ShallowSphError

__all__ = ["CheckpointError", "save", "load", "FORMAT", "VERSION"]

FORMAT = "shallowsph-checkpoint"
VERSION = 1


class CheckpointError(ShallowSphError):
    """A checkpoint file is missing, truncated, corrupt, or of an unknown format or version."""


def _layer_dict(layer) -> dict:
    return dict(vars(layer))


def save(sim, path) -> pathlib.Path:
    """Writes ``sim`` to ``path`` atomically (a temporary file in the same folder, then a
    rename), so a crash mid-write never leaves a half-written checkpoint under ``path``."""
    from .layers import AbsorbingLayer

    path = pathlib.Path(path)
    scene = sim.scene
    data = sim._sim.checkpoint()
    boundaries = {
        side: ({"absorbing_layer": _layer_dict(kind)} if isinstance(kind, AbsorbingLayer) else kind)
        for side, kind in scene.boundaries.items()
    }
    meta = dict(
        format=FORMAT,
        version=VERSION,
        package=_version(),
        precision=sim.precision,
        dim=sim.dim,
        core=sim._core_args,
        options=sim.options,
        user_options=sim.user_options,
        scene=dict(lo=scene.lo, hi=scene.hi, dx=scene.dx, gravity=scene.gravity,
                   corners=scene.corners, boundaries=boundaries,
                   depth=scene.depth if isinstance(scene.depth, (int, float)) else None),
        time=data["time"],
        steps=data["steps"],
        initial_diagnostics=_plain(sim.initial_diagnostics),
    )
    arrays = {k: v for k, v in data.items() if isinstance(v, np.ndarray)}
    scalars = {k: v for k, v in data.items() if not isinstance(v, np.ndarray)}
    meta["scalars"] = scalars
    arrays["still_depth"] = sim._still_depth
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8), **arrays)
    folder = path.parent if str(path.parent) else pathlib.Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(buffer.getvalue())
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _plain(d):
    if d is None:
        return None
    return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}


def _version() -> str:
    from . import __version__

    return __version__


def read(path):
    """The metadata and arrays of a checkpoint file, checked."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint file at {str(path)!r}")
    try:
        with open(path, "rb") as f, np.load(f, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise CheckpointError(
            f"{str(path)!r} is not a readable shallowsph checkpoint (truncated or corrupt?): {exc}"
        ) from exc
    if "meta" not in arrays:
        raise CheckpointError(f"{str(path)!r} is not a shallowsph checkpoint (no metadata)")
    try:
        meta = json.loads(arrays.pop("meta").tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{str(path)!r} has corrupt metadata: {exc}") from exc
    if meta.get("format") != FORMAT:
        raise CheckpointError(f"{str(path)!r} is not a shallowsph checkpoint")
    if meta.get("version") != VERSION:
        raise CheckpointError(
            f"{str(path)!r} is checkpoint format version {meta.get('version')}; this shallowsph "
            f"({_version()}) reads version {VERSION}"
        )
    return meta, arrays


def load(cls, path, scene=None):
    """Resumes the simulation saved at ``path`` (see :meth:`Simulation.load`)."""
    from .layers import AbsorbingLayer
    from .scene import Scene

    meta, arrays = read(path)
    s = meta["scene"]
    if scene is None:
        boundaries = {
            side: (AbsorbingLayer(**kind["absorbing_layer"]) if isinstance(kind, dict) else kind)
            for side, kind in s["boundaries"].items()
        }
        depth = s["depth"] if s["depth"] is not None else 1.0
        scene = Scene(lo=tuple(s["lo"]), hi=tuple(s["hi"]), dx=s["dx"], depth=depth,
                      boundaries=boundaries, gravity=s["gravity"], corners=s["corners"])
        if s["depth"] is None:
            scene.depth = _unknown_depth
    still = arrays.pop("still_depth")
    data = dict(arrays, **meta["scalars"])
    core = meta["core"]
    absorbing = core["absorbing"]
    if absorbing is not None:
        absorbing = tuple(absorbing)
    try:
        inner = CoreSimulation.restore(core["lo"], core["hi"], [tuple(x) for x in core["sides"]],
                                       meta["precision"], meta["options"], absorbing, data)
    except (ValueError, TypeError) as exc:
        raise CheckpointError(f"{str(path)!r} does not hold a consistent state: {exc}") from exc
    sim = cls.__new__(cls)
    sim.scene = scene
    sim.options = meta["options"]
    sim.user_options = meta["user_options"]
    sim.precision = meta["precision"]
    sim._core_args = core
    sim._still_depth = still
    sim._sim = inner
    initial = meta.get("initial_diagnostics")
    if initial is not None and "momentum" in initial:
        initial["momentum"] = np.asarray(initial["momentum"])
    sim.initial_diagnostics = initial
    return sim


def _unknown_depth(points):
    raise ShallowSphError(
        "the still-water depth of this checkpoint's scene was a Python function, which a "
        "checkpoint cannot store; pass the scene: Simulation.load(path, scene=...)"
    )
