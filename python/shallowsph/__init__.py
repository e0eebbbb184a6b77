"""shallowsph: shallow-water SPH in 1D and 2D with absorbing layers, on a Rust core.

The main objects:

- :class:`Scene`: the physical domain, still-water depth (or a bed and a level), initial
  state and boundaries; :class:`Bathymetry` rasters and :class:`Manning` friction;
- :class:`Simulation`: runs a scene (``run(until=...)``) and returns NumPy arrays;
- :class:`Gauges`: wave-gauge time series at fixed points (``sim.run(..., gauges=g)``);
- :func:`sweep`: a parameter grid on any executor or a dask.distributed Client;
- :mod:`shallowsph.analysis`: exact solutions (d'Alembert, Stoker) to compare against;
- :mod:`shallowsph.scenefile`, :mod:`shallowsph.io`, :mod:`shallowsph.plot`: TOML scene
  files, NetCDF run files, figures.
"""

from ._core import __version__
from .errors import (CheckpointError, OutputError, SceneFileError, ShallowSphError,
                     LayerEmptied, SimulationBusy, SimulationDiverged)
from .layers import AbsorbingLayer
from .scene import Scene
from .terrain import Bathymetry, Manning
from .waves import IrregularWave, RegularWave
from .simulation import Simulation
from .reflection import Reflection, reflection, infinity_scene
from .gauges import Gauges
from .shapes import shape
from .sweep import sweep
from . import analysis

__all__ = [
    "AbsorbingLayer",
    "Scene",
    "Bathymetry",
    "Manning",
    "RegularWave",
    "IrregularWave",
    "Simulation",
    "Reflection",
    "reflection",
    "infinity_scene",
    "Gauges",
    "shape",
    "sweep",
    "SceneFileError",
    "ShallowSphError",
    "CheckpointError",
    "OutputError",
    "SimulationDiverged",
    "LayerEmptied",
    "SimulationBusy",
    "analysis",
    "documentation",
    "__version__",
]


def documentation() -> dict:
    """The documentation installed with the package: ``{name: path}`` of each Markdown page.

    The docstrings cite these pages as ``docs/NAME.md``; they are the repository's ``docs/``
    folder, figures and data included. ``shallowsph docs [NAME]`` prints the same.
    """
    import pathlib

    folder = pathlib.Path(__file__).resolve().parent / "docs"
    return {page.stem: page for page in sorted(folder.glob("*.md"))}


def __getattr__(name):
    # Submodules with optional dependencies load on first use: ss.plot, ss.io, ...
    if name in ("plot", "io", "scenefile", "progress", "experiments"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'shallowsph' has no attribute {name!r}")
