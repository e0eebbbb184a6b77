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
those of :mod:`shallowsph.shapes` (:class:`Gaussian`, :class:`DamBreak`, ..., importable from
here too), so a scene built from a file can be written back with :meth:`Scene.to_toml` and
pickled for a sweep. A scene built with a Python function (a lambda) cannot be written: build
its fields from shapes.
"""

from __future__ import annotations

import dataclasses
import pathlib
from typing import Any, Optional

import numpy as np

from . import _toml, shapes
from . import options as _options
from ._toml import dumps, scene_table, simulation_table
from .errors import SceneFileError
from .gauges import Gauges
from .scene import Scene
from .shapes import (SHAPES, Box, Cosine, DamBreak, Gaussian, Linear, Pulses, Sech2, Shape,
                     Uniform, shape)
from .simulation import Simulation, check_scales

# The shapes of shallowsph.shapes stay importable from here, where they used to live.
__all__ = [
    "SceneFileError",
    "SceneFile",
    *(name for name in shapes.__all__ if name != "from_table"),
    "load",
    "loads",
    "scene_from_toml",
    "dumps",
    "scene_table",
    "simulation_table",
]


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

    def _error(self, table: str, exc: Exception) -> SceneFileError:
        where = f"{self.path}: " if self.path is not None else ""
        return SceneFileError(f"{where}`{table}`: {exc}")

    def make_simulation(self, **overrides):
        """A :class:`~shallowsph.Simulation` of the scene with the file's options.

        Raises
        ------
        SceneFileError
            If the scene's initial state is invalid (``[scene]``: a non-positive initial
            depth, ...) or an option is (``[simulation]``).
        """
        options = {**self.simulation, **overrides}
        # The checks Simulation makes, in its order, each blamed on its table.
        try:
            state = self.scene.initial_state()
        except (TypeError, ValueError) as exc:
            raise self._error("scene", exc) from None
        try:
            resolved = _options.resolve(options, layered=bool(self.scene.layers),
                                        min_depth=float(np.min(state["depth"])),
                                        bed=self.scene.bed is not None)
        except (TypeError, ValueError) as exc:
            raise self._error("simulation", exc) from None
        try:
            check_scales(self.scene, state, resolved)
        except ValueError as exc:
            raise self._error("scene", exc) from None
        try:
            return Simulation(self.scene, **options)
        except (TypeError, ValueError) as exc:
            if isinstance(exc, SceneFileError):
                raise
            raise self._error("simulation", exc) from None

    def make_gauges(self, sim=None):
        """The ``[run.gauges]`` as :class:`~shallowsph.Gauges`, or None; checked against
        ``sim`` (the gauges lie in its domain) when given.

        Raises
        ------
        SceneFileError
            If the gauges are invalid or lie outside the domain (``run.gauges``).
        """
        g = self.run.get("gauges")
        if g is None:
            return None
        try:
            gauges = Gauges(**g)
            if sim is not None:
                gauges._bind(sim)
        except (TypeError, ValueError) as exc:
            raise self._error("run.gauges", exc) from None
        return gauges


def loads(text: str, *, path=None, overrides=None) -> SceneFile:
    """Parses scene-file TOML text; see :func:`load`."""
    scene, simulation, run = _toml.read(text, Scene, path=path, overrides=overrides)
    return SceneFile(scene=scene, simulation=simulation, run=run, text=text,
                     path=None if path is None else pathlib.Path(path))


def load(source, *, overrides=None) -> SceneFile:
    """Reads a scene file: a path (str or PathLike) or TOML text.

    Parameters
    ----------
    source : str or PathLike
        A path, or TOML text (a string with a newline, or with ``=`` that does not name an
        existing file).
    overrides : dict, optional
        Dotted keys and values set after parsing, before the checks: ``{"scene.dx": 0.05,
        "simulation.kernel": "cubic_spline"}`` (what ``shallowsph run --set`` passes). A
        numeric part indexes a list: ``"scene.eta.0.amplitude"``. :attr:`SceneFile.text`
        stays the text as read.

    Returns
    -------
    SceneFile
        The scene, the Simulation options and the run settings.

    Raises
    ------
    SceneFileError
        If the text is not TOML or breaks the schema; the message names the key.
    """
    text, path = _toml.read_source(source)
    return loads(text, path=path, overrides=overrides)


def scene_from_toml(source) -> Scene:
    """The :class:`~shallowsph.Scene` of a scene file (path or TOML text)."""
    return Scene.from_toml(source)
