"""Simulation: runs a :class:`~shallowsph.Scene` with the Rust core."""

from __future__ import annotations

import math
import os
from typing import Optional

import numpy as np

from . import _core
from .scene import SIDES, Scene

__all__ = ["Simulation"]

KERNELS = ("cubic_spline", "wendland_c2", "wendland_c4")
FORMULATIONS = ("auto", "summation", "continuity")
PRESSURES = ("auto", "symmetric", "difference")
SMOOTHING_LENGTHS = ("auto", "variable", "fixed")
VISCOSITIES = ("monaghan", "lax_friedrichs", "none")
SWITCHES = ("morris_monaghan", None)
PRECISIONS = ("float64", "float32")
#: Presets: what each sets (measured in docs/tradeoffs.md).
PRESETS = {
    "fast": dict(kernel="cubic_spline", cfl=0.6),
    "balanced": dict(),
    "accurate": dict(kernel="wendland_c2", smoothing=1.5, cfl=0.2),
}



def _choice(name: str, value, allowed) -> object:
    if value not in allowed:
        raise ValueError(f"`{name}` must be one of {allowed}, got {value!r}")
    return value


def _number(name: str, value, *, low: float, high: float = math.inf, low_open=True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"`{name}` must be a number, got {type(value).__name__}")
    value = float(value)
    ok = math.isfinite(value) and (value > low if low_open else value >= low) and value <= high
    if not ok:
        bound = f"> {low}" if low_open else f">= {low}"
        upper = "" if high == math.inf else f" and <= {high}"
        raise ValueError(f"`{name}` must be a finite number {bound}{upper}, got {value}")
    return value


class Simulation:
    """A shallow-water SPH run of a scene.

    Parameters
    ----------
    scene : Scene
        What to simulate.
    kernel : {"wendland_c2", "cubic_spline", "wendland_c4"}
        Smoothing kernel (all with support 2h).
    smoothing : float, default 1.3
        Smoothing length over particle spacing, h = smoothing * dx, in [0.8, 4].
    threads : int, optional
        Worker threads; default all cores. Results are bitwise identical for any count.
    cfl : float, default 0.3
        Courant number of the adaptive step dt = cfl min h / (c + |v|), c = sqrt(g A).
    formulation : {"auto", "summation", "continuity"}
        How the depth is obtained. ``"summation"``: kernel summation with variable smoothing
        length and grad-h terms (Rodriguez-Paz & Bonet 2005). ``"continuity"``: depth evolved
        by the continuity equation with a fixed h. ``"auto"`` is continuity when the scene has
        absorbing layers (their sink acts on the evolved depth), else summation.
    smoothing_length : {"auto", "variable", "fixed"}
        For the summation formulation: ``"variable"`` solves h_i = smoothing (m_i/A_i)^(1/D)
        with the depth each step (Newton-Raphson, grad-h terms), so the kernel follows water
        that spreads or piles up; ``"fixed"`` keeps each particle's initial h: one kernel sum
        and one gradient per pair, about 1.5x cheaper per step (BENCHMARKS.md), with the
        pressure gradient in the form ``pressure`` says. ``"auto"`` is variable for summation.
        The continuity formulation always has a fixed h.
    pressure : {"auto", "symmetric", "difference"}
        Pressure-gradient form of the continuity formulation and of the fixed-h summation.
        ``"symmetric"`` conserves momentum and survives bores, but its linear wave speed rests
        on lattice sums of the kernel's second derivative and is 5 % (h = 1.3 dx) to 18 %
        (1.5 dx) off. ``"difference"`` has the right wave speed (1 %) and is exact for a
        uniform depth on any particle arrangement, which the absorbing layers need, but does
        not conserve momentum and diverges on dam breaks. ``"auto"`` is difference with
        layers, else symmetric (tests/test_analytic.py, docs/tradeoffs.md).
    viscosity : {"monaghan", "lax_friedrichs", "none"}
        Artificial viscosity, acting on compressing pairs only.
    alpha : float, default 1.0
        Viscosity coefficient; with a switch it is the initial value's ceiling, see
        ``alpha_max``.
    switch : {"morris_monaghan", None}
        Per-particle viscosity switch (Morris & Monaghan 1997): alpha decays to ``alpha_min``
        in smooth flow and rises to ``alpha_max`` in bores. ``None`` keeps ``alpha`` constant.
    alpha_min, alpha_max : float, default 0.0 and 1.0
        Range of the switch (``alpha_min=None`` means 0: smooth waves travel undamped).
    switch_decay : float, default 0.2
        Decay constant l of the switch, tau = h / (l c).
    precision : {"float64", "float32"}
        Floating-point precision of the particle state. float32 resolves depth changes down
        to about 1e-4 of the depth (positions of tens of metres carry 1e-6 m of round-off):
        fine for waves of a few percent of H, not for 1e-3 H (11 % error on the linear pulse).
    preset : {None, "fast", "balanced", "accurate"}
        Sets kernel, smoothing, cfl and precision where they are left at their defaults
        (explicit values win); measured in docs/tradeoffs.md:

        - ``"fast"``: cubic spline, cfl 0.6 (half the steps): linear pulse 1.3 % of a,
          Stoker 0.10 % of h_left, wave train loss 1.3 % over 50 wavelengths, 0.4-0.6x the
          default's time;
        - ``"balanced"``: the defaults: pulse 1.4 %, Stoker 0.12 %, train loss 1.8 %;
        - ``"accurate"``: Wendland C2 at h = 1.5 dx, cfl 0.2: pulse 0.13 %, Stoker 0.11 %,
          train loss 1.1 %, 1.2-1.4x the default's time.
    rollback : bool, default True
        Keep a copy of the state before each step, so that a step that diverges raises
        :class:`SimulationDiverged` with the last good state in place (and savable). The copy
        costs 96 bytes per particle in 2D at float64 (BENCHMARKS.md); ``False`` saves it, and
        a diverged run is then left in its diverged (non-finite) state.

    Examples
    --------
    >>> import numpy as np, shallowsph as ss
    >>> scene = ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.1,
    ...                  eta=lambda p: 0.01 * np.exp(-((p[:, 0] - 10.0) / 1.0) ** 2))
    >>> sim = ss.Simulation(scene)
    >>> sim.run(until=1.0)
    >>> sim.time
    1.0
    """

    def __init__(
        self,
        scene: Scene,
        kernel: str = "wendland_c2",
        smoothing: float = 1.3,
        threads: Optional[int] = None,
        *,
        cfl: float = 0.3,
        formulation: str = "auto",
        smoothing_length: str = "auto",
        pressure: str = "auto",
        viscosity: str = "monaghan",
        alpha: float = 1.0,
        switch: Optional[str] = "morris_monaghan",
        alpha_min: Optional[float] = None,
        alpha_max: float = 1.0,
        switch_decay: float = 0.2,
        precision: str = "float64",
        preset: Optional[str] = None,
        rollback: bool = True,
    ):
        if not isinstance(scene, Scene):
            raise TypeError(f"`scene` must be a shallowsph.Scene, got {type(scene).__name__}")
        if preset is not None:
            if preset not in PRESETS:
                raise ValueError(f"`preset` must be one of {tuple(PRESETS)} or None, got {preset!r}")
            # A preset sets the knobs left at their defaults; explicit values win.
            given = dict(kernel=kernel, smoothing=smoothing, cfl=cfl, precision=precision)
            defaults = dict(kernel="wendland_c2", smoothing=1.3, cfl=0.3, precision="float64")
            chosen = {k: v for k, v in PRESETS[preset].items() if given[k] == defaults[k]}
            kernel = chosen.get("kernel", kernel)
            smoothing = chosen.get("smoothing", smoothing)
            cfl = chosen.get("cfl", cfl)
            precision = chosen.get("precision", precision)
        self.preset = preset
        if not isinstance(rollback, (bool, np.bool_)):
            raise TypeError(f"`rollback` must be True or False, got {rollback!r}")
        rollback = bool(rollback)
        _choice("kernel", kernel, KERNELS)
        _choice("formulation", formulation, FORMULATIONS)
        _choice("pressure", pressure, PRESSURES)
        _choice("smoothing_length", smoothing_length, SMOOTHING_LENGTHS)
        _choice("viscosity", viscosity, VISCOSITIES)
        _choice("switch", switch, SWITCHES)
        _choice("precision", precision, PRECISIONS)
        smoothing = _number("smoothing", smoothing, low=0.8, high=4.0, low_open=False)
        cfl = _number("cfl", cfl, low=0.0, high=1.0)
        alpha = _number("alpha", alpha, low=0.0, low_open=False)
        if alpha_min is not None:
            alpha_min = _number("alpha_min", alpha_min, low=0.0, low_open=False)
        alpha_max = _number("alpha_max", alpha_max, low=0.0, low_open=False)
        if alpha_min is not None and alpha_min > alpha_max:
            raise ValueError(f"`alpha_min` ({alpha_min}) must not exceed `alpha_max` ({alpha_max})")
        switch_decay = _number("switch_decay", switch_decay, low=0.0)
        if threads is not None:
            if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
                raise TypeError(f"`threads` must be an int or None, got {type(threads).__name__}")
            if threads < 1:
                raise ValueError(f"`threads` must be >= 1, got {threads}")
            threads = int(threads)
        layered = bool(scene.layers)
        # The layer's sink needs the depth as a state variable it can relax, and a pressure
        # gradient that vanishes for the uniform depth it leaves (docs/absorbing-layers.md).
        if formulation == "auto":
            formulation = "continuity" if layered else "summation"
        if smoothing_length == "auto":
            smoothing_length = "variable" if formulation == "summation" else "fixed"
        elif smoothing_length == "variable" and formulation == "continuity":
            raise ValueError(
                "`smoothing_length='variable'` needs formulation='summation': the continuity "
                "formulation evolves the depth with each particle's h fixed"
            )
        if pressure == "auto":
            pressure = "difference" if layered else "symmetric"
        if alpha_min is None:
            alpha_min = 0.0
        self.scene = scene
        #: The keyword arguments as given, for re-creating the run (checkpoints, sweeps).
        self.user_options = dict(
            kernel=kernel, smoothing=smoothing, threads=threads, cfl=cfl,
            formulation=formulation, smoothing_length=smoothing_length, pressure=pressure,
            viscosity=viscosity, alpha=alpha, switch=switch, alpha_min=alpha_min,
            alpha_max=alpha_max, switch_decay=switch_decay, precision=precision, rollback=rollback,
        )
        self.options = dict(
            kernel=kernel,
            smoothing=smoothing,
            cfl=cfl,
            gravity=scene.gravity,
            formulation=formulation,
            smoothing_length=smoothing_length,
            pressure=pressure,
            viscosity=viscosity,
            alpha=alpha,
            switch=switch,
            alpha_min=alpha_min,
            alpha_max=alpha_max,
            switch_decay=switch_decay,
            threads=threads,
            rollback=rollback,
        )
        self.precision = precision
        state = scene.initial_state()
        sides = [
            (s, "wall" if s in scene.layers else scene.boundaries[s])
            for axis in SIDES[: scene.dim]
            for s in axis
        ]
        absorbing = None
        if layered:
            first = next(iter(scene.layers.values()))
            absorbing = (scene.layer_specs(), scene.corners, list(scene.lo), list(scene.hi),
                         first.split, first.tangential)
        self._still_depth = scene.still_depth(state["position"])
        self._core_args = dict(lo=list(scene.box_lo), hi=list(scene.box_hi), sides=sides,
                               absorbing=absorbing)
        self._sim = _core.CoreSimulation(
            list(scene.box_lo),
            list(scene.box_hi),
            sides,
            state["position"],
            state["velocity"],
            state["depth"],
            state["area"],
            precision,
            self.options,
            absorbing,
        )
        #: Diagnostics at t = 0, for water budgets.
        self.initial_diagnostics = self.diagnostics()

    # -- running ---------------------------------------------------------------------------
    def run(
        self,
        until: float,
        *,
        every: Optional[float] = None,
        output=None,
        callback=None,
        gauges=None,
        progress: Optional[bool] = None,
        checkpoint=None,
        checkpoint_steps: Optional[int] = None,
        checkpoint_seconds: Optional[float] = None,
    ) -> None:
        """Advances to exactly ``t = until`` [s], optionally recording the run.

        The GIL is released while computing; Ctrl-C raises KeyboardInterrupt between chunks of
        about 0.1 s and leaves the simulation at a consistent earlier time.

        Parameters
        ----------
        until : float
            End time [s], >= :attr:`time`.
        every : float, optional
            Snapshot interval [s]: the run stops on the times ``k * every`` to write a
            snapshot to ``output`` and call ``callback``. Without it, snapshots are taken at
            the start and at ``until`` only.
        output : str or PathLike, optional
            NetCDF file to write at the end (through xarray, CF conventions): particle
            snapshots, the domain totals, the ``gauges`` series and the scene as an
            attribute; see :mod:`shallowsph.io`. Also written, up to where it stopped, if
            the run is interrupted or diverges.
        callback : callable, optional
            ``callback(sim)`` at each snapshot time, for in-process recording.
        gauges : Gauges or list of Gauges, optional
            Recorded every step or every ``Gauges.every``; see :class:`~shallowsph.Gauges`.
        progress : bool, optional
            A progress bar (tqdm) over simulated time with steps per second. Default: shown
            on runs longer than a couple of seconds when standard error is a terminal and
            ``CI`` is not set; ``False`` never, ``True`` always.
        checkpoint : str or PathLike, optional
            Saves the run there (:meth:`save`, atomically) every ``checkpoint_steps`` steps
            or ``checkpoint_seconds`` seconds of wall time, and at the end. Checkpoints are
            taken between steps without changing them, so the run is bitwise the same with or
            without. Not combined with ``every``/``output``/``callback``/``gauges``.
        checkpoint_steps : int, optional
        checkpoint_seconds : float, optional

        Examples
        --------
        >>> import shallowsph as ss
        >>> scene = ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.2,
        ...                  eta=ss.shape("gaussian", center=[10.0], width=1.0, amplitude=0.01))
        >>> sim = ss.Simulation(scene)
        >>> g = ss.Gauges([[5.0], [15.0]], every=0.1)
        >>> frames = []
        >>> sim.run(until=1.0, every=0.5, gauges=g, callback=lambda s: frames.append(s.time))
        >>> frames, g.eta.shape
        ([0.0, 0.5, 1.0], (11, 2))
        """
        if isinstance(until, bool) or not isinstance(until, (int, float, np.integer, np.floating)):
            raise TypeError(f"`until` must be a number, got {type(until).__name__}")
        until = float(until)
        if not math.isfinite(until) or until < self.time:
            raise ValueError(
                f"`until` must be a finite time >= the current time {self.time} s, got {until}"
            )
        if checkpoint is not None:
            if any(x is not None for x in (every, output, callback, gauges)):
                raise ValueError(
                    "`checkpoint` is not combined with `every`, `output`, `callback` or "
                    "`gauges` yet; checkpoint in a loop of run() calls instead"
                )
            if checkpoint_steps is not None and (isinstance(checkpoint_steps, bool) or int(checkpoint_steps) < 1):
                raise ValueError(f"`checkpoint_steps` must be >= 1, got {checkpoint_steps}")
            if checkpoint_seconds is not None and not (float(checkpoint_seconds) > 0):
                raise ValueError(f"`checkpoint_seconds` must be > 0, got {checkpoint_seconds}")
            while True:
                done = self._sim.advance(
                    until,
                    None if checkpoint_seconds is None else float(checkpoint_seconds),
                    None if checkpoint_steps is None else int(checkpoint_steps),
                )
                self.save(checkpoint)
                if done:
                    return
        if (every is None and output is None and callback is None and gauges is None
                and progress is False):
            self._sim.advance(until)
            return
        from .io import drive

        drive(self, until, every=every, output=output, callback=callback, gauges=gauges,
              progress=progress)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self._sim.time

    @property
    def steps(self) -> int:
        """Time steps taken."""
        return self._sim.steps

    @property
    def dim(self) -> int:
        """Spatial dimension."""
        return self._sim.dim

    @property
    def memory_bytes(self) -> int:
        """Bytes the engine holds between steps: the particle state, the rollback copy (see
        ``rollback``), the sorted particles and wall images, the neighbour grid and scratch.
        In 2D at float64 about 320 bytes per particle, 220 without the rollback copy."""
        return self._sim.memory_bytes

    def __len__(self) -> int:
        return len(self._sim)

    # -- checkpoints -----------------------------------------------------------------------
    def save(self, path) -> None:
        """Writes a checkpoint to ``path`` (atomically: temporary file, then rename).

        The file (NumPy ``.npz`` with versioned JSON metadata) holds the whole state, rates
        included, so :meth:`load` continues bitwise identically to a run that never stopped.
        """
        from . import checkpoint

        checkpoint.save(self, path)

    @classmethod
    def load(cls, path, scene: Optional[Scene] = None) -> "Simulation":
        """Resumes a simulation saved by :meth:`save`.

        Parameters
        ----------
        path : str or path-like
        scene : Scene, optional
            The scene, if its still-water depth was a Python function (a checkpoint stores
            the domain, boundaries and layers, not functions).

        Raises
        ------
        shallowsph.CheckpointError
            If the file is missing, truncated, corrupt, or of another format version.
        """
        from . import checkpoint

        return checkpoint.load(cls, path, scene)

    # -- results ---------------------------------------------------------------------------
    def particles(self) -> dict:
        """Particle arrays, in the lattice order of :meth:`Scene.lattice`.

        Returns
        -------
        dict
            ``"position"`` (N, dim) [m], ``"velocity"`` (N, dim) [m/s], ``"depth"`` (N,) [m],
            ``"volume"`` (N,) water volume per particle [m^(dim+1)], ``"smoothing_length"``
            (N,) [m], ``"alpha"`` (N,) viscosity coefficient. New arrays in the simulation's
            precision.
        """
        return self._sim.particles()

    def _points(self, points) -> np.ndarray:
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim == 1 and self.dim == 1:
            pts = pts[:, None]
        if pts.ndim != 2 or pts.shape[1] != self.dim:
            raise ValueError(f"`points` must have shape (M, {self.dim}), got {np.shape(points)}")
        if not np.all(np.isfinite(pts)):
            raise ValueError("`points` must be finite")
        return np.ascontiguousarray(pts)

    def sample(self, points, *, include_layers: bool = False) -> dict:
        """Depth and velocity interpolated at ``points``.

        Shepard-normalised SPH interpolation, ``f(x) = sum_j V_j f_j W_j / sum_j V_j W_j`` with
        ``V_j = m_j / A_j``: exact for uniform fields; NaN where no particle is within a kernel
        support, and outside the physical domain unless ``include_layers``.

        Parameters
        ----------
        points : array_like, shape (M, dim)
            Where to sample [m].
        include_layers : bool, default False
            Also sample inside absorbing layers.

        Returns
        -------
        dict
            ``"depth"`` (M,) [m] and ``"velocity"`` (M, dim) [m/s].
        """
        pts = self._points(points)
        depth, velocity = self._sim.interpolate(pts)
        if not include_layers and self.scene.layers:
            outside = ~self.scene.in_domain(pts)
            depth[outside] = np.nan
            velocity[outside] = np.nan
        return {"depth": depth, "velocity": velocity}

    def depth_at(self, points, *, include_layers: bool = False) -> np.ndarray:
        """Water depth interpolated at ``points`` (M, dim) [m]; see :meth:`sample`.

        Returns
        -------
        numpy.ndarray, shape (M,)
        """
        return self.sample(points, include_layers=include_layers)["depth"]

    def diagnostics(self) -> dict:
        """Totals over the physical domain (layers excluded), per unit water density.

        Returns
        -------
        dict
            - ``"volume"``: water volume in the physical domain [m^(dim+1)];
            - ``"momentum"`` (dim,): sum m v [m^(dim+2)/s];
            - ``"energy"``: kinetic + potential, sum m (|v|^2 + g A) / 2 [m^(dim+3)/s^2], with
              ``"kinetic"`` and ``"potential"`` separately;
            - ``"wave_energy"``: energy of the disturbance, sum a (A |v|^2 + g (A - H)^2) / 2 with
              a = m/A the particle's area and H the still depth: 0 for still water;
            - ``"volume_exchanged"``: net volume that entered the domain from the layers
              since t = 0, so ``volume == initial volume + volume_exchanged`` to round-off;
            - ``"volume_layers"``: water in the layers; ``"volume_sink"``: net volume the
              layers' sinks added since t = 0, so ``volume + volume_layers`` equals the initial
              total plus ``volume_sink``.

            Multiply by the water density (kg/m^3) for SI mass, momentum and energy.
        """
        core = self._sim.diagnostics()
        p = self._sim.particles()
        inside = ~p["in_layer"]
        m = p["volume"].astype(np.float64)
        v = p["velocity"].astype(np.float64)
        a = p["depth"].astype(np.float64)
        g = self.scene.gravity
        mi, vi, ai, hi = m[inside], v[inside], a[inside], self._still_depth[inside]
        kinetic = 0.5 * float(np.sum(mi * np.sum(vi**2, axis=1)))
        potential = 0.5 * g * float(np.sum(mi * ai))
        area = mi / ai
        wave = 0.5 * float(np.sum(area * (ai * np.sum(vi**2, axis=1) + g * (ai - hi) ** 2)))
        return {
            "volume": float(np.sum(mi)),
            "momentum": np.sum(mi[:, None] * vi, axis=0),
            "energy": kinetic + potential,
            "kinetic": kinetic,
            "potential": potential,
            "wave_energy": wave,
            "volume_exchanged": core["volume_exchanged"],
            "volume_layers": float(np.sum(m[~inside])),
            "volume_sink": core["volume_sink"],
        }

    def __repr__(self) -> str:
        return (
            f"Simulation(t={self.time:.6g} s, steps={self.steps}, n={len(self)}, "
            f"dim={self.dim}, {self.options['formulation']}, {self.options['kernel']})"
        )
