"""Checkpoints: save a simulation to a file and resume it bitwise identically."""

from __future__ import annotations

import io
import json
import os
import pathlib
import tempfile
import zipfile

import numpy as np

from ._core import CoreSimulation, __version__
from .errors import CheckpointError, ShallowSphError
from .layers import AbsorbingLayer
from .options import core_arguments, core_layout, core_options
from .scene import Scene

__all__ = ["CheckpointError", "save", "load", "read", "FORMAT", "VERSION"]

FORMAT = "shallowsph-checkpoint"
#: 2 stores the scene's core layout (options.core_layout) and the preset; 1 stored the core's
#: positional arguments, and is still read.
VERSION = 2
READS = (1, 2)


def save(sim, path) -> pathlib.Path:
    """Writes ``sim`` to ``path`` atomically (a temporary file in the same folder, then a
    rename), so a crash mid-write never leaves a half-written checkpoint under ``path``."""
    path = pathlib.Path(path)
    scene = sim.scene
    data = sim._sim.checkpoint()
    boundaries = {
        side: ({"absorbing_layer": dict(vars(kind))} if isinstance(kind, AbsorbingLayer) else kind)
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
                   depth=scene.depth if isinstance(scene.depth, (int, float)) else None),
        time=data["time"],
        steps=data["steps"],
        initial_diagnostics=_plain(sim.initial_diagnostics),
    )
    arrays = {k: v for k, v in data.items() if isinstance(v, np.ndarray)}
    meta["scalars"] = {k: v for k, v in data.items() if not isinstance(v, np.ndarray)}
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
    if meta.get("version") not in READS:
        raise CheckpointError(
            f"{str(path)!r} is checkpoint format version {meta.get('version')}; this shallowsph "
            f"({__version__}) reads versions {', '.join(map(str, READS))}"
        )
    if meta["version"] == 1:
        meta = _from_version_1(meta)
    return meta, arrays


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


def _scene(s: dict) -> Scene:
    """The scene stored in a checkpoint's metadata (its depth only if it was a number)."""
    boundaries = {
        side: (AbsorbingLayer(**kind["absorbing_layer"]) if isinstance(kind, dict) else kind)
        for side, kind in s["boundaries"].items()
    }
    depth = s["depth"] if s["depth"] is not None else 1.0
    scene = Scene(lo=tuple(s["lo"]), hi=tuple(s["hi"]), dx=s["dx"], depth=depth,
                  boundaries=boundaries, gravity=s["gravity"], corners=s["corners"])
    if s["depth"] is None:
        scene.depth = _unknown_depth
    return scene


def load(cls, path, scene=None):
    """Resumes the simulation saved at ``path`` as a ``cls`` (see :meth:`Simulation.load`)."""
    meta, arrays = read(path)
    layout = meta["layout"]
    if scene is None:
        scene = _scene(meta["scene"])
    elif (json.loads(json.dumps(core_layout(scene))) != layout
          or scene.gravity != meta["scene"]["gravity"]):
        raise CheckpointError(
            f"the scene given is not the one {str(path)!r} was made with (its box, sides, "
            "layers or gravity differ)"
        )
    still = arrays.pop("still_depth")
    data = dict(arrays, **meta["scalars"])
    resolved = meta["user_options"]
    options = core_options(resolved, meta["scene"]["gravity"])
    try:
        core = CoreSimulation.restore(data=data,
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
