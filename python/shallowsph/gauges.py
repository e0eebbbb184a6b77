"""Wave gauges: depth and velocity time series at fixed points."""

from __future__ import annotations

import math
from typing import Iterator, Optional, Sequence

import numpy as np

from ._checks import number
from ._datasets import gauges_dataset
from .plot import gauge_series

__all__ = ["Gauges", "grid_times", "interval"]


def interval(name: str, value) -> Optional[float]:
    """A recording interval [s]: None, or a finite number > 0."""
    return number(name, value, low=0.0, low_open=True, optional=True)


class Gauges:
    """Wave gauges at fixed points: surface elevation and velocity time series.

    Pass them to :meth:`Simulation.run <shallowsph.Simulation.run>`, which records them every
    time step, or every ``every`` seconds of simulated time, including the start of the run::

        g = ss.Gauges([[30.0], [50.0]], every=0.05)
        sim.run(until=20.0, gauges=g)
        g.t, g.eta, g.u          # (T,), (T, M), (T, M, dim)

    Values are the simulation's SPH interpolation (:meth:`Simulation.sample
    <shallowsph.Simulation.sample>`) at the gauge points.

    Parameters
    ----------
    points : array_like, shape (M, dim)
        Gauge positions [m]. A 1-D array of M numbers is M points of a 1D scene.
    every : float, optional
        Sampling interval [s] on the grid ``k * every``; default every time step.
    names : sequence of str, optional
        One name per gauge; default ``"g0"``, ``"g1"``, ...
    include_layers : bool, default False
        Allow gauges inside absorbing layers (otherwise a gauge must lie in the physical
        domain).

    Attributes
    ----------
    points : numpy.ndarray, shape (M, dim)
    names : list of str
    """

    def __init__(
        self,
        points,
        every: Optional[float] = None,
        names: Optional[Sequence[str]] = None,
        include_layers: bool = False,
    ):
        pts = np.array(points, dtype=np.float64)
        if pts.ndim == 1:
            pts = pts[:, None]
        if pts.ndim != 2 or len(pts) == 0 or pts.shape[1] not in (1, 2):
            raise ValueError(
                f"`points` must have shape (M, dim) with M >= 1 and dim 1 or 2, got {np.shape(points)}"
            )
        if not np.all(np.isfinite(pts)):
            raise ValueError("`points` must be finite")
        self.points = pts
        self.every = interval("every", every)
        if names is None:
            names = [f"g{i}" for i in range(len(pts))]
        names = [str(n) for n in names]
        if len(names) != len(pts):
            raise ValueError(f"`names` must have {len(pts)} entries (one per gauge), got {len(names)}")
        if len(set(names)) != len(names):
            raise ValueError(f"`names` must be distinct, got {names}")
        self.names = names
        self.include_layers = bool(include_layers)
        self._sim = None
        self._still = None
        self._t: list = []
        self._depth: list = []
        self._velocity: list = []
        self._cache = None

    # -- recording ------------------------------------------------------------------------
    def _bind(self, sim) -> None:
        if self._sim is sim:
            return
        if self._sim is not None:
            raise ValueError(
                "these Gauges already record another Simulation; make new Gauges for this one"
            )
        scene = sim.scene
        if self.points.shape[1] != scene.dim:
            raise ValueError(
                f"the gauge points are {self.points.shape[1]}D but the scene is {scene.dim}D"
            )
        if self.include_layers:
            inside = np.all((self.points >= scene.box_lo) & (self.points <= scene.box_hi), axis=1)
            where = f"the computational box {list(scene.box_lo)} .. {list(scene.box_hi)}"
        else:
            inside = scene.in_domain(self.points)
            where = f"the physical domain {list(scene.lo)} .. {list(scene.hi)}"
        if not np.all(inside):
            bad = int(np.flatnonzero(~inside)[0])
            raise ValueError(
                f"gauge {self.names[bad]!r} at {self.points[bad].tolist()} lies outside {where}"
            )
        self._sim = sim
        # The reference the surface elevation is taken from: the still depth, or over a bed
        # level - bed (negative on dry ground, so that a gauge the run-up wets reads the
        # surface's height above the level, depth + bed - level).
        self._still = (scene.still_depth(self.points) if scene.bed is None
                       else scene.level - scene.bed_at(self.points))

    def record(self, sim) -> None:
        """Samples ``sim`` now (once per simulated time: a repeated time is skipped)."""
        self._bind(sim)
        t = sim.time
        if self._t and t <= self._t[-1]:
            return
        s = sim.sample(self.points, include_layers=self.include_layers)
        self._t.append(t)
        self._depth.append(np.asarray(s["depth"], dtype=np.float64))
        self._velocity.append(np.asarray(s["velocity"], dtype=np.float64))
        self._cache = None

    def due(self, t0: float, t1: float) -> np.ndarray:
        """Sample times in ``(t0, t1]`` on the ``every`` grid (empty without ``every``)."""
        if self.every is None:
            return np.empty(0)
        return np.array(list(grid_times(self.every, t0, t1)), dtype=np.float64)

    # -- results --------------------------------------------------------------------------
    def _arrays(self):
        if self._cache is None:
            m, dim = self.points.shape
            t = np.array(self._t, dtype=np.float64)
            depth = np.array(self._depth).reshape(len(t), m)
            velocity = np.array(self._velocity).reshape(len(t), m, dim)
            still = np.zeros(m) if self._still is None else self._still
            self._cache = (t, depth, depth - still[None, :], velocity)
        return self._cache

    @property
    def t(self) -> np.ndarray:
        """Sample times, shape (T,) [s]."""
        return self._arrays()[0]

    @property
    def depth(self) -> np.ndarray:
        """Water depth, shape (T, M) [m]."""
        return self._arrays()[1]

    @property
    def eta(self) -> np.ndarray:
        """Surface elevation above the still water, depth - H, shape (T, M) [m]."""
        return self._arrays()[2]

    @property
    def u(self) -> np.ndarray:
        """Depth-averaged velocity, shape (T, M, dim) [m/s]."""
        return self._arrays()[3]

    @property
    def still_depth(self) -> Optional[np.ndarray]:
        """Still-water depth H at the gauges, shape (M,) [m] (None before recording)."""
        return self._still

    def __len__(self) -> int:
        return len(self.points)

    def to_dataset(self):
        """The series as an :class:`xarray.Dataset` (the ``gauge_*`` variables of a run file).

        Dimensions ``gauge_time`` and ``gauge`` (the gauge names: ``ds.gauge_eta.sel(gauge=
        "west")``); variables ``gauge_eta``, ``gauge_depth``, ``gauge_u`` (and ``gauge_v`` in
        2D); coordinates ``gauge_x`` (``gauge_y``). CF ``featureType = "timeSeries"``.
        """
        return gauges_dataset(self)

    def plot(self, ax=None, variable: str = "eta"):
        """The series against time; see :func:`shallowsph.plot.gauge_series`."""
        return gauge_series(self, ax=ax, variable=variable)

    def __repr__(self) -> str:
        every = "every step" if self.every is None else f"every {self.every:g} s"
        return f"Gauges({len(self)} points, {every}, {len(self._t)} samples)"


def grid_times(every: float, t0: float, t1: float = math.inf) -> Iterator[float]:
    """Times ``k * every`` in ``(t0, t1]``, to a relative 1e-9 of ``every``, in order: a time
    within that tolerance of ``t1`` is ``t1``. ``t1`` may be infinite (the times never end)."""
    if not t1 > t0:
        return
    tol = 1e-9 * every
    k = math.floor((t0 + tol) / every) + 1
    last = math.floor((t1 + tol) / every) if math.isfinite(t1) else None
    while last is None or k <= last:
        t = every * float(k)
        if t > t0 + tol:
            if k == last and t > t1 - tol:
                t = t1
            yield min(t, t1)
        k += 1
