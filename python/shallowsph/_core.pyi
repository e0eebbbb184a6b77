"""Type stubs of the compiled module ``shallowsph._core`` (rust/python/src).

The Python API (:class:`shallowsph.Simulation`) wraps :class:`CoreSimulation`; the arrays
are NumPy arrays in the simulation's precision (float64 or float32).
"""

from typing import Any, Callable, Optional, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str

class ShallowSphError(Exception):
    """Base class of every exception shallowsph raises of its own."""

class SimulationDiverged(ShallowSphError):
    """The state became non-finite or a depth non-positive during a run."""

class LayerEmptied(ShallowSphError):
    """An absorbing layer ran out of particles: a mean current carried its water into the
    domain, and the run would go on finite and wrong. The state is the one after the step
    that emptied it."""

# The option and layer tables are declared once per language: python/shallowsph/options.py
# (OPTIONS, core_options, core_arguments) and Scene.layer_specs (scene.py) write them;
# rust/core/src/config.rs (Config::from_options, Layer::from_options, Layers::from_options)
# reads them, and its errors name the key.
_Options = dict[str, Any]
# {"layers": [layer spec tables], "corners": "sum" | "max", "lo": [...], "hi": [...],
#  "split": bool, "tangential": float, "filter": float | None, "level": float | None,
#  "drift": float | None, "drift_time": float | None [s]},
#  or None without layers.
_Absorbing = Optional[dict[str, Any]]

class _Particles(TypedDict):
    position: npt.NDArray[np.floating]  # (N, dim) [m]
    velocity: npt.NDArray[np.floating]  # (N, dim) [m/s]
    depth: npt.NDArray[np.floating]  # (N,) [m]
    volume: npt.NDArray[np.floating]  # (N,) water volume [m^(dim+1)]
    smoothing_length: npt.NDArray[np.floating]  # (N,) [m]
    alpha: npt.NDArray[np.floating]  # (N,) viscosity coefficient
    in_layer: npt.NDArray[np.bool_]  # (N,)
    id: npt.NDArray[np.int64]  # (N,) unique over the run

class _Diagnostics(TypedDict):
    volume: float
    momentum: npt.NDArray[np.float64]  # (dim,)
    kinetic: float
    potential: float
    volume_sink: float
    volume_exchanged: float

class CoreSimulation:
    """The compiled simulation; :class:`shallowsph.Simulation` wraps it."""

    def __init__(
        self,
        lo: Sequence[float],
        hi: Sequence[float],
        sides: Sequence[tuple[str, str]],
        position: npt.NDArray[np.float64],
        velocity: npt.NDArray[np.float64],
        depth: npt.NDArray[np.float64],
        area: npt.NDArray[np.float64],
        precision: str,
        options: _Options,
        absorbing: _Absorbing = None,
        terrain: Optional[dict[str, Any]] = None,
        fields: Optional[dict[int, Callable[..., Any]]] = None,
    ) -> None:
        """Builds a simulation; ``sides`` lists (name, "wall" | "periodic") for x-, x+, y-,
        y+ in that order; ``fields`` maps a layer's index to its wave function
        (``shallowsph.waves.WaveField``). Raises ValueError for bad arguments."""
    @staticmethod
    def restore(
        lo: Sequence[float],
        hi: Sequence[float],
        sides: Sequence[tuple[str, str]],
        precision: str,
        options: _Options,
        absorbing: _Absorbing,
        data: dict[str, Any],
        terrain: Optional[dict[str, Any]] = None,
        fields: Optional[dict[int, Callable[..., Any]]] = None,
    ) -> "CoreSimulation":
        """Resumes a run from a :meth:`checkpoint` dict."""
    def checkpoint(self) -> dict[str, Any]:
        """The full state to resume from (arrays in the simulation's precision)."""
    def advance(
        self, until: float, seconds: Optional[float] = None, steps: Optional[int] = None
    ) -> bool:
        """Advances to exactly ``until`` [s], with the GIL released; checks for Ctrl-C
        (KeyboardInterrupt) about every 0.1 s. With ``seconds`` (wall time) or ``steps``,
        stops early at a step boundary without changing the steps; returns whether ``until``
        was reached. Raises SimulationDiverged or LayerEmptied."""
    @property
    def time(self) -> float:
        """Simulated time [s]."""
    @property
    def steps(self) -> int:
        """Steps taken."""
    @property
    def memory_bytes(self) -> int:
        """Heap bytes the engine holds between steps."""
    @property
    def next_dt(self) -> float:
        """The next time step [s]."""
    @property
    def dim(self) -> int:
        """Spatial dimension (1 or 2)."""
    def __len__(self) -> int:
        """Number of particles."""
    def particles(self) -> _Particles:
        """Particle arrays (new arrays, in the order the particles were given)."""
    def ids(self) -> npt.NDArray[np.int64]:
        """Each particle's id, unique over the run."""
    def origins(self) -> npt.NDArray[np.int64]:
        """Each particle's ancestor among those of the start or the last restore."""
    def interpolate(
        self, points: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.floating], npt.NDArray[np.floating]]:
        """Depth (M,) [m] and velocity (M, dim) [m/s] interpolated at ``points`` (M, dim)."""
    def diagnostics(self) -> _Diagnostics:
        """Totals: volume, momentum (dim,), kinetic and potential energy, layer budgets."""

def sample_raster(raster: tuple, points: np.ndarray) -> np.ndarray:
    """A raster ``(origin, spacing, shape, values)`` bilinear at ``points`` (M, dim)."""

def incident_wave(spec: dict, points: np.ndarray, t: float,
                  still: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A generating layer's wave (its core spec) at ``points`` (M, dim), time ``t`` [s] and
    still depths ``still`` (M,): eta (M,) and velocity (M, dim)."""
