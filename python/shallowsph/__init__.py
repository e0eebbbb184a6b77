"""shallowsph: shallow-water SPH in 1D and 2D with absorbing layers, on a Rust core.

The main objects:

- :class:`Scene`: the physical domain, still-water depth, initial state and boundaries;
- :class:`Simulation`: runs a scene (``run(until=...)``) and returns NumPy arrays;
- :mod:`shallowsph.analysis`: exact solutions (d'Alembert, Stoker) to compare against.
"""

from ._core import ShallowSphError, SimulationDiverged, __version__
from .layers import AbsorbingLayer
from .scene import Scene
from .simulation import Simulation
from .reflection import Reflection, reflection, infinity_scene
from . import analysis

__all__ = [
    "AbsorbingLayer",
    "Scene",
    "Simulation",
    "Reflection",
    "reflection",
    "infinity_scene",
    "ShallowSphError",
    "SimulationDiverged",
    "analysis",
    "__version__",
]
