"""Simulation: runs a :class:`~shallowsph.Scene` with the Rust core."""

from __future__ import annotations

import copy
import functools
import inspect
import threading
from typing import Optional, Union

import numpy as np

from . import checkpoint as _checkpoint
from . import options as _options
from . import run as _run
from ._datasets import _splits, splits
from ._core import CoreSimulation
from .errors import SimulationBusy, SimulationDiverged
from .scene import Scene

__all__ = ["Simulation"]


def _exclusive(method):
    """Runs ``method`` with the simulation to itself: a call from a second thread while
    another call is in progress raises :class:`SimulationBusy` naming both (the same thread
    may nest calls: a run's callback reads the simulation)."""
    name = method.__name__

    @functools.wraps(method)
    def exclusive(self, *args, **kwargs):
        if not self._lock.acquire(blocking=False):
            busy, owner = self._busy or ("(a call that just ended)", "another")
            raise SimulationBusy(
                f"Simulation.{name} was called from thread "
                f"{threading.current_thread().name!r} while Simulation.{busy} is in progress "
                f"in thread {owner!r}; a Simulation serves one call at a time: read it from "
                "the run's callback, or after the run (or give each thread its own, "
                "copy.deepcopy(sim))"
            )
        outer = self._busy is None
        if outer:
            self._busy = (name, threading.current_thread().name)
        try:
            return method(self, *args, **kwargs)
        finally:
            if outer:
                self._busy = None
            self._lock.release()

    return exclusive


class Simulation:
    """A shallow-water SPH run of a scene.

    Parameters
    ----------
    scene : Scene
        What to simulate. The options below are keyword-only; :mod:`shallowsph.options`
        declares them (names, defaults, allowed values, presets, the ``"auto"`` rules).
    kernel : {"wendland_c2", "cubic_spline", "wendland_c4"}
        Smoothing kernel (all with support 2h).
    smoothing : float, default 1.3
        Smoothing length over particle spacing, h = smoothing * dx, in [0.8, 4].
    threads : int, optional
        Worker threads; default all cores. Results are bitwise identical for any count.
    cfl : float, default 0.3
        Courant number of the adaptive step dt = cfl min h / (c + |v|), c = sqrt(g A).
    formulation : {"auto", "summation", "continuity", "riemann"}
        How the depth is obtained. ``"riemann"`` (what ``"auto"`` chooses, for every scene,
        with or without absorbing layers): the depth evolved by the continuity equation with
        Riemann-solver fluxes between pairs (Vila 1999; Zhang, Hu & Adams 2017), weighted by a
        shock sensor, kernel-corrected gradients with fourth-order pair differences, and the
        background pressure of ``background_depth``: still water exactly at rest on any
        particle arrangement, momentum conserved to round-off, bores captured, the 2D radial
        Gaussian within 0.7 % at dx = w / 10 (docs/scheme.md). ``"summation"``: kernel
        summation with variable smoothing length and grad-h terms (Rodriguez-Paz & Bonet
        2005), the old default: its square lattice relaxes in 2D. ``"continuity"``: depth
        evolved by the continuity equation with a fixed h and artificial viscosity. The two
        older ones stay for comparison (docs/scheme.md measures them all).
    smoothing_length : {"auto", "variable", "fixed"}
        For the summation formulation: ``"variable"`` solves h_i = smoothing (m_i/A_i)^(1/D)
        with the depth each step (Newton-Raphson, grad-h terms), so the kernel follows water
        that spreads or piles up; ``"fixed"`` keeps each particle's initial h: one kernel sum
        and one gradient per pair, about 1.5x cheaper per step (BENCHMARKS.md), with the
        pressure gradient in the form ``pressure`` says. ``"auto"`` is variable for summation.
        The evolved-depth formulations set h themselves: fixed for continuity; for riemann it
        grows with a particle's volume, h = max(h, smoothing (m/A)^(1/D)), so stretched flow
        keeps its neighbours.
    pressure : {"auto", "blended", "symmetric", "difference"}
        Pressure-gradient form. For the Riemann scheme, ``"blended"`` (its ``"auto"``) weights
        the conservative symmetric form by each particle's shock sensor and the consistent
        difference form by the rest: conservative at a bore (Rankine-Hugoniot), consistent in
        smooth flow, where the symmetric form's geometric part buckles the particle lattice
        wherever the depth is not the background depth (docs/scheme.md, finding 9). Momentum
        is then conserved at bores and drifts elsewhere by an amount that falls with dx.
        ``"symmetric"`` conserves momentum to round-off everywhere, but a lake deeper than
        ``background_depth`` does not stay at rest (in 2D it grows currents from round-off
        within tens of seconds). For the continuity formulation and the fixed-h summation:
        ``"symmetric"`` conserves momentum and survives bores, but its linear wave speed rests
        on lattice sums of the kernel's second derivative and is 5 % (h = 1.3 dx) to 18 %
        (1.5 dx) off; ``"difference"`` has the right wave speed (1 %) and is exact for a
        uniform depth on any particle arrangement, which the absorbing layers need, but does
        not conserve momentum and diverges on dam breaks; ``"auto"`` is symmetric, except
        for the continuity formulation with layers (difference). ``"blended"`` needs the
        Riemann scheme.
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
    background_depth : float, optional
        A depth H0 [m] whose pressure g H0^2 / 2 the conservative evolved-depth forms
        (``formulation="continuity"``, or ``"riemann"`` with ``pressure="blended"`` or ``"symmetric"``) take out
        of their pair sums. A constant pressure exerts no force on the water, but in the
        discrete sum it is the zero-order error that, for shallow water, sets the symmetric
        form's wave speed (28 % off on the 1D pulse without it). With H0 the still depth, or
        the smallest depth of the scene, still water stays exactly at rest on any particle
        arrangement and momentum stays conserved. Default (None): the scene's smallest
        initial depth for the Riemann scheme, 0 for the others.
    reconstruct : bool, default False
        Summation formulation: the viscosity sees the velocity jump between each pair's linear
        reconstructions at its midpoint (kernel-corrected gradients, minmod-limited) instead
        of the plain difference, so smooth flow is spared and grid-scale noise and bores are
        damped in full (use it with ``switch=None``). A candidate of docs/scheme.md: it halves
        the Stoker error and slows the 2D lattice drift a thousandfold, not yet to rest.
    precision : {"float64", "float32"}
        Floating-point precision of the particle state. float32 resolves depth changes down
        to about 1e-4 of the depth (positions of tens of metres carry 1e-6 m of round-off):
        fine for waves of a few percent of H, not for 1e-3 H (11 % error on the linear pulse).
    preset : {None, "fast", "balanced", "accurate"}
        Sets kernel, smoothing, cfl and precision where they are left at their defaults
        (explicit values win); measured in docs/tradeoffs.md:

        - ``"fast"``: cubic spline, cfl 0.6 (half the steps): 2D radial Gaussian 1.4 % of its
          peak at dx = w / 10, linear pulse 0.42 % of a, Stoker 0.32 % of h_left at dx = 0.02,
          0.5-0.6x the default's time;
        - ``"balanced"``: the defaults: Gaussian 0.74 %, pulse 0.30 %, Stoker 0.23 %;
        - ``"accurate"``: Wendland C4, cfl 0.2: Gaussian 0.58 %, pulse 0.29 %, Stoker 0.20 %,
          1.6x the default's time (h = 1.5 dx, the old ``accurate``, is worse on the new
          scheme: 1.25 % on the Gaussian). Numbers from ``bench/scheme_study.py --quick``
          (docs/scheme.md); docs/tradeoffs.md still holds the old default's table.
    rollback : bool, default True
        Keep a copy of the state before each step, so that a step that diverges raises
        :class:`SimulationDiverged` with the last good state in place (and savable). The copy
        costs 72 bytes per particle in 2D at float64 (BENCHMARKS.md); ``False`` saves it, and
        a diverged run is then left in its diverged (non-finite) state.
    split_spacing : float, optional
        Split a particle whose spacing (its area m / A, to the power 1/dim) grows beyond
        ``split_spacing * scene.dx`` into two daughters along the direction the flow
        stretches it, each with half its water, its depth and smoothing length, and the
        velocity the flow has where it stands (its velocity gradient times the offset;
        Riemann formulation only; the split keeps volume, momentum and the potential energy
        exactly, the kinetic energy gains the resolved shear's, and a strongly stretching
        flow gains up to 0.02 % of its wave energy, falling with dx). In the absorbing
        layers, and only there, two
        neighbouring particles whose areas fell below ``(scene.dx / split_spacing)^dim``
        (and a quarter of the split limit) are merged into one at their centre of mass,
        with their water, momentum and area: a layer a current flows into would otherwise
        fill with ever thinner particles. For flows that stretch the particles for good: a
        mean current that draws water out of an absorbing layer (a bore leaving through
        layers keeps Stoker's middle state within 1 % with 1.5 to 80 s in 1D, at a
        bounded count, docs/absorbing-layers.md). Over a bed, a front running onto dry
        ground is refined by it, and no particle near a free edge may then gain more
        u . n + 2 c (the Riemann invariant, 2 sqrt(g h0) in Ritter's fan) than its
        neighbours had at the step's start: without that bound the daughters outran the
        exact front, by more as dx fell. With it Ritter's front trails the exact one by
        7.6, 4.6 and 2.7 % at dx 0.01, 0.005 and 0.0025 (split 2, t = 1 s; docs/coast.md).
        Default None: only the layers' particles are split (below).
        Daughters are appended with new ids (``particles()["id"]``); of a merged pair the
        lower index keeps its id and the other is removed, so the rows after it move up.
        Run files then hold a ``particle_id`` and as many rows per snapshot as the most
        particles any snapshot had, the unused ones NaN.
    layer_split_spacing : float or None, default 1.5
        Where ``split_spacing`` is not given, split and merge as it does in the absorbing
        layers only: a mean current that leaves a layer (behind a bore, or the Stokes drift
        of steep waves out of a wave maker) draws its particles out through the layer's
        inner edge, and the layer refills instead of emptying (:class:`LayerEmptied`).
        The domain's particles are never split, so the interior scheme is the same with or
        without layers; small waves stretch no particle that far, and their runs are
        bitwise those without it. Under the Riemann formulation and where there are
        layers; None turns it off (the particle count then never changes).
    max_particles : int, optional
        The most particles splitting may make (default four times the initial count); while
        the count is there, no more particles are split (``len(sim)`` is the count; merging
        makes room again).
    shifting : float, optional
        Particle shifting's coefficient kappa: after each step a particle moves by
        -kappa h c dt grad C, down the gradient of the particles' concentration
        C = sum_j V_j W_ij, and takes its depth along (A += grad A . dr; its velocity and
        water it keeps, so volume is exact and momentum unchanged by it). A disordered
        arrangement (a jitter, the daughters of splitting) then relaxes toward one whose
        areas fill the space evenly; without it a lake at rest on a 1D jitter grew from
        round-off to 1e-3 m/s in 40 s (docs/scheme.md, finding 13). Default (None): 0.03 for
        the Riemann scheme over a flat bed, 0 over a bed (not supported there: the wet-dry
        edge) and for the other formulations. 0 turns it off.
    overlap : float, optional
        The overlap relaxation's coefficient kappa, over a bed: where the particles' areas
        overlap, their concentration C = sum_j V_j W_ij above 1.25 (a swash packs the
        particles at its front, which the evolved depth does not see), a particle's depth
        rises toward A C / 1.25 at the rate kappa c / h (c = sqrt(g A)); its water it keeps,
        so volume is exact. Without it the water of regular breaking waves on a 1:10 beach
        hid in packed particles at the swash front, and the beach above the still shoreline
        dried within 50 s (docs/coast.md, "Water the swash packs"). Default (None): 0.1 for
        the Riemann scheme over a bed; 0 without a bed (refused there: nothing to act on) and
        for the other formulations. 0 turns it off.

    Notes
    -----
    A Simulation pickles through its checkpoint form (:meth:`save`'s bytes and the scene, so
    the scene's functions must pickle) and resumes bitwise identically; ``copy.deepcopy``
    and ``copy.copy`` both give an independent simulation (the copy shares the scene, which
    is not changed by running). One thread at a time: a call while another thread's call
    is in progress raises :class:`~shallowsph.SimulationBusy`.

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

    def __init__(self, scene: Scene, **options):
        if not isinstance(scene, Scene):
            raise TypeError(f"`scene` must be a shallowsph.Scene, got {type(scene).__name__}")
        state = scene.initial_state()
        # Over a bed the water has free edges, where the dry side's pressure is zero: no
        # background pressure (docs/coast.md).
        min_depth = 0.0 if scene.bed is not None else float(np.min(state["depth"]))
        resolved = _options.resolve(options, layered=bool(scene.layers), min_depth=min_depth,
                                    bed=scene.bed is not None)
        check_scales(scene, state, resolved)
        _check_splitting(resolved, len(state["depth"]))
        layout = _options.core_layout(scene)
        core = CoreSimulation(
            position=state["position"],
            velocity=state["velocity"],
            depth=state["depth"],
            area=state["area"],
            terrain=scene.terrain(resolved["smoothing"]),
            fields=scene.wave_fields() or None,
            **_options.core_arguments(layout, _options.core_options(resolved, scene.gravity,
                                                                            scene.dx),
                                      resolved["precision"]),
        )
        self._attach(scene, resolved, options.get("preset"), layout, core,
                     scene.still_depth(state["position"]))

    # The one place that sets up the wrapper: __init__ and load (checkpoint.load) both end here.
    def _attach(self, scene: Scene, resolved: dict, preset: Optional[str], layout: dict,
                core: CoreSimulation, still_depth: np.ndarray,
                initial_diagnostics: Optional[dict] = None) -> None:
        self.scene = scene
        #: The preset asked for (None if none); its settings are in :attr:`user_options`.
        self.preset = preset
        #: Every option, checked and with no "auto" left, for re-creating the run
        #: (checkpoints, scene files, sweeps).
        self.user_options = dict(resolved)
        #: The options the core runs with (:attr:`user_options` and the gravity).
        self.options = _options.core_options(resolved, scene.gravity, scene.dx)
        self.precision = resolved["precision"]
        self._layout = layout
        self._still = np.asarray(still_depth, dtype=np.float64)
        self._sim = core
        #: Set when a run without the rollback copy diverged (its message).
        self._diverged = None
        self._lock = threading.RLock()
        #: (call, thread name) of the call in progress, or None.
        self._busy = None
        #: Diagnostics at t = 0, for water budgets.
        self.initial_diagnostics = (
            self.diagnostics() if initial_diagnostics is None else initial_diagnostics
        )

    @property
    def _still_depth(self) -> np.ndarray:
        """Each particle's still-water depth at its starting point [m]: where splitting and
        merging change the count (``split_spacing``, ``layer_split_spacing``), its ancestor's (a particle of the
        start or of the restored checkpoint)."""
        if _splits(self):
            return self._still[self._sim.origins()]
        return self._still

    @classmethod
    def _from_core(cls, scene: Scene, resolved: dict, preset: Optional[str], layout: dict,
                   core: CoreSimulation, still_depth: np.ndarray,
                   initial_diagnostics: Optional[dict]) -> "Simulation":
        """A Simulation around an already-built core (a restored checkpoint)."""
        sim = cls.__new__(cls)
        sim._attach(scene, resolved, preset, layout, core, still_depth, initial_diagnostics)
        return sim

    # -- running ---------------------------------------------------------------------------
    @_exclusive
    def run(
        self,
        until: Optional[float] = None,
        *,
        steps: Optional[int] = None,
        every: Optional[float] = None,
        output=None,
        callback=None,
        gauges=None,
        progress: Optional[bool] = None,
        checkpoint=None,
        checkpoint_steps: Optional[int] = None,
        checkpoint_seconds: Optional[float] = None,
    ) -> None:
        """Advances to exactly ``t = until`` [s], or by ``steps`` time steps, optionally
        recording the run and checkpointing it.

        The GIL is released while computing; Ctrl-C raises KeyboardInterrupt between chunks of
        about 0.1 s and leaves the simulation at a consistent earlier time.

        Parameters
        ----------
        until : float, optional
            End time [s], >= :attr:`time`. Needed unless ``steps`` is given.
        steps : int, optional
            Stop after this many time steps (or at ``until``, if that comes first). The steps
            are the ones a run to ``until`` takes; without ``until`` they are never shortened
            to land on an end time (see :attr:`next_dt`).
        every : float, optional
            Snapshot interval [s]: the run stops on the times ``k * every`` to write a
            snapshot to ``output`` and call ``callback``. Without it, snapshots are taken at
            the start and at ``until`` only.
        output : str or PathLike, optional
            NetCDF run file (CF conventions): particle snapshots, the domain totals, the
            ``gauges`` series and the scene as an attribute; see :mod:`shallowsph.io`. Its
            folder is checked before the first step; each snapshot is appended (and synced)
            as it is taken, so memory stays bounded, to ``output + ".part"``, renamed to
            ``output`` at the end. A run that is interrupted, diverges or raises keeps its
            file up to where it stopped, with the reason in the ``status`` attribute
            (``"complete"`` otherwise). Needs netCDF4 (``pip install 'shallowsph[io]'``).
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
            without; they combine with every other keyword.
        checkpoint_steps : int, optional
        checkpoint_seconds : float, optional
            How often ``checkpoint`` is written; without either, only at the end.

        Raises
        ------
        shallowsph.OutputError
            If ``output``'s folder is missing or not writable (before any step), or a write
            fails during the run: the message says what the file kept.
        shallowsph.SimulationDiverged
            See :class:`~shallowsph.SimulationDiverged`; ``output`` keeps the run up to it.
            Also, before any step, when a run of this simulation made with
            ``rollback=False`` diverged: its state is the diverged one.
        shallowsph.LayerEmptied
            When a mean current has carried an absorbing layer's particles into the domain
            (a dam break's flow behind its waves) and the layer could not refill: its
            splitting was turned off (``layer_split_spacing=None``), or it reached
            ``max_particles``. The layer's outer edge is a wall, so its particles leave with
            the water, and from then on the domain beside it would be wrong. The message
            names the layer and the fix; the state is the one after that step.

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
        if self._diverged is not None:
            raise SimulationDiverged(
                f"this simulation was made with rollback=False and its run diverged "
                f"({self._diverged}): it holds the diverged state, which no run can continue; "
                "start again from the scene or from a checkpoint saved before, or keep the "
                "rollback copy (the default), which leaves the last good state to go on from"
            )
        try:
            _run.drive(self, self._sim, until, steps=steps, every=every, output=output,
                       callback=callback, gauges=gauges, progress=progress,
                       checkpoint=checkpoint, checkpoint_steps=checkpoint_steps,
                       checkpoint_seconds=checkpoint_seconds)
        except SimulationDiverged as exc:
            if not self.user_options["rollback"]:
                self._diverged = str(exc)  # the state is the diverged one: save() refuses it
            raise

    @property
    @_exclusive
    def time(self) -> float:
        """Simulated time [s]."""
        return self._sim.time

    @property
    @_exclusive
    def steps(self) -> int:
        """Time steps taken."""
        return self._sim.steps

    @property
    @_exclusive
    def next_dt(self) -> float:
        """The next time step [s] the core will take (before any shortening to land on an
        end time): ``cfl min h / (c + |v|)`` of the current state."""
        return self._sim.next_dt

    @property
    @_exclusive
    def dim(self) -> int:
        """Spatial dimension."""
        return self._sim.dim

    @property
    @_exclusive
    def memory_bytes(self) -> int:
        """Bytes the engine holds between steps: the particle state, the rollback copy (see
        ``rollback``), the sorted particles and wall images, the neighbour grid and scratch.
        In 2D at float64 about 320 bytes per particle, 220 without the rollback copy."""
        return self._sim.memory_bytes

    @_exclusive
    def __len__(self) -> int:
        return len(self._sim)

    # -- checkpoints -----------------------------------------------------------------------
    @_exclusive
    def save(self, path) -> None:
        """Writes a checkpoint to ``path`` (atomically: temporary file, then rename).

        The file (NumPy ``.npz`` with versioned JSON metadata) holds the whole state, rates
        included, so :meth:`load` continues bitwise identically to a run that never stopped.

        Raises
        ------
        shallowsph.CheckpointError
            If a run of this simulation, made with ``rollback=False``, diverged: it holds the
            diverged state, which :meth:`load` could not resume.
        """
        _checkpoint.save(self, path)

    @classmethod
    def load(cls, path, scene: Optional[Scene] = None, *,
             threads: Union[int, None, str] = "saved") -> "Simulation":
        """Resumes a simulation saved by :meth:`save`.

        Parameters
        ----------
        path : str or path-like
        scene : Scene, optional
            The scene, if its still-water depth was a Python function (a checkpoint stores
            the domain, boundaries and layers, not functions).
        threads : int, None or "saved", optional
            Worker threads for the resumed run; None uses all cores, ``"saved"`` (the
            default) the saved run's. The results are bitwise the same for any count, so a
            run can be resumed on another machine.

        Raises
        ------
        shallowsph.CheckpointError
            If the file is missing, truncated, corrupt (its time not finite, ...), a single
            ``.npy`` array, or of another format version, or ``scene`` is not the one the run
            was made with (another dimension, particle count, box, sides, layers or gravity).
        TypeError
            If ``threads`` is not ``"saved"``, None or an int.
        ValueError
            If ``threads`` is below 1 or more than 8 per core on this machine.
        """
        return _checkpoint.load(cls, path, scene, threads=threads)

    # -- copies and pickles: through the checkpoint ----------------------------------------
    @_exclusive
    def _checkpoint_bytes(self) -> bytes:
        return _checkpoint.to_bytes(self, "a copy")

    def __reduce__(self):
        return _restore, (type(self), self._checkpoint_bytes(), self.scene)

    def __deepcopy__(self, memo):
        return _restore(type(self), self._checkpoint_bytes(), copy.deepcopy(self.scene, memo))

    def __copy__(self):
        # A shallow copy would share the engine (advancing one advanced both): copy the state.
        return _restore(type(self), self._checkpoint_bytes(), self.scene)

    # -- results ---------------------------------------------------------------------------
    @_exclusive
    def particles(self) -> dict:
        """Particle arrays, in the lattice order of :meth:`Scene.lattice`.

        Returns
        -------
        dict
            ``"position"`` (N, dim) [m], ``"velocity"`` (N, dim) [m/s], ``"depth"`` (N,) [m],
            ``"volume"`` (N,) water volume per particle [m^(dim+1)], ``"smoothing_length"``
            (N,) [m], ``"alpha"`` (N,) artificial viscosity coefficient (0 under the Riemann
            scheme, which has none), ``"in_layer"`` (N,) bool, ``"id"`` (N,) int64, and
            over a bed ``"bed"`` (N,), the bed elevation under each particle [m]. New
            arrays in the simulation's precision.

            ``"id"`` names each particle for the whole run: its index here, unless particle
            splitting and merging (``split_spacing``, and in the absorbing layers
            ``layer_split_spacing``) change the count. Then a daughter is
            appended with a new id, and of two particles merged in a layer the lower index
            keeps its id and place while the other is removed (the rows after it move up).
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

    @_exclusive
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
            ``"depth"`` (M,) [m], ``"velocity"`` (M, dim) [m/s] and ``"surface"`` (M,) [m],
            the free-surface elevation; over a bed, all NaN where the point is dry.
        """
        pts = self._points(points)
        depth, velocity, surface = self._sim.interpolate(pts)
        if not include_layers and self.scene.layers:
            outside = ~self.scene.in_domain(pts)
            depth[outside] = np.nan
            velocity[outside] = np.nan
            surface[outside] = np.nan
        if self.scene.bed is not None:
            dry = np.isnan(surface)
            depth[dry] = np.nan
            velocity[dry] = np.nan
        return {"depth": depth, "velocity": velocity, "surface": surface}

    def surface_at(self, points, *, include_layers: bool = False) -> np.ndarray:
        """Free-surface elevation interpolated at ``points`` (M, dim) [m]: the particles'
        ``depth + bed``, NaN where dry (below the bed at the point, or no water within a
        kernel's reach); over a flat bed given by ``depth``, the depth. See :meth:`sample`.

        Returns
        -------
        numpy.ndarray, shape (M,)
        """
        return self.sample(points, include_layers=include_layers)["surface"]

    def depth_at(self, points, *, include_layers: bool = False) -> np.ndarray:
        """Water depth interpolated at ``points`` (M, dim) [m]; see :meth:`sample`.

        Returns
        -------
        numpy.ndarray, shape (M,)
        """
        return self.sample(points, include_layers=include_layers)["depth"]

    @_exclusive
    def diagnostics(self) -> dict:
        """Totals over the physical domain (layers excluded), per unit water density.

        Returns
        -------
        dict
            - ``"volume"``: water volume in the physical domain [m^(dim+1)];
            - ``"momentum"`` (dim,): sum m v [m^(dim+2)/s];
            - ``"energy"``: kinetic + potential, sum m (|v|^2 + g A) / 2 [m^(dim+3)/s^2]
              (over a bed the potential is sum m g (A / 2 + z_b)), with
              ``"kinetic"`` and ``"potential"`` separately;
            - ``"wave_energy"``: energy of the disturbance, sum a (A |v|^2 + g (A - H)^2) / 2 with
              (over a bed A - H is the surface's rise above ``level``)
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
        area = mi / ai
        if "bed" in p:
            # Over a bed: potential g m (A/2 + z_b), and the surface's rise above the level.
            bi = p["bed"].astype(np.float64)[inside]
            potential = g * float(np.sum(mi * (0.5 * ai + bi)))
            rise = ai + bi - self.scene.level
        else:
            potential = 0.5 * g * float(np.sum(mi * ai))
            rise = ai - hi
        wave = 0.5 * float(np.sum(area * (ai * np.sum(vi**2, axis=1) + g * rise ** 2)))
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
        try:
            return (
                f"Simulation(t={self.time:.6g} s, steps={self.steps}, n={len(self)}, "
                f"dim={self.dim}, {self.options['formulation']}, {self.options['kernel']})"
            )
        except SimulationBusy:  # a debugger or log line in another thread: do not raise
            busy, owner = self._busy or ("a call", "another")
            return (f"Simulation(busy: {busy} in thread {owner!r}, "
                    f"{self.options['formulation']}, {self.options['kernel']})")


def _restore(cls, data: bytes, scene: Scene) -> Simulation:
    """The simulation of the checkpoint bytes ``data`` with its ``scene`` (unpickling)."""
    return _checkpoint.load(cls, "(a pickled or copied Simulation)", scene, data=data)


#: Headroom kept below the largest float of the precision for the initial momentum flux
#: g A^2 / 2 + A |v|^2: the scheme multiplies it by kernel gradients and sums it over
#: neighbours, and a flux that overflows makes dt zero (the run would never advance).
FLUX_HEADROOM = 1e-12


def check_scales(scene: Scene, state: dict, resolved: dict) -> None:
    """Refuses an initial state the arithmetic cannot step: a momentum flux that overflows
    the precision, or a CFL time step that underflows it."""
    info = np.finfo(np.float32 if resolved["precision"] == "float32" else np.float64)
    g = scene.gravity
    a = state["depth"]
    with np.errstate(over="ignore", invalid="ignore"):
        speed2 = np.sum(state["velocity"] ** 2, axis=1)
        flux = 0.5 * g * a * a + a * speed2
        worst = int(np.argmax(np.where(np.isfinite(flux), flux, np.inf)))
        if not flux[worst] < float(info.max) * FLUX_HEADROOM:
            p = state["position"][worst].tolist()
            raise ValueError(
                f"the initial state is too large for {resolved['precision']} arithmetic: at "
                f"{p} the depth ({a[worst]:.3g} m, from `depth`, `eta` or a layer's "
                f"`depth_out`), the velocity ({np.max(np.abs(state['velocity'][worst])):.3g} "
                f"m/s, `velocity`) and "
                f"`gravity` ({g:.3g}) make a momentum flux g A^2/2 + A |v|^2 of "
                f"{flux[worst]:.3g}, above {float(info.max) * FLUX_HEADROOM:.3g}: the scheme's sums would "
                "overflow and the time step become 0. Check the units of these"
            )
        signal = np.sqrt(g * a) + np.sqrt(speed2)
        dt = resolved["cfl"] * resolved["smoothing"] * min(scene.spacing) / float(np.max(signal))
    if not dt >= float(info.tiny):
        raise ValueError(
            f"the CFL time step cfl h / (c + |v|) = {dt:.3g} s underflows {resolved['precision']} "
            f"(`cfl` = {resolved['cfl']:.3g}, `gravity` = {g:.3g}, fastest signal "
            f"{float(np.max(signal)):.3g} m/s): the run could not advance"
        )


def _signature() -> inspect.Signature:
    """``(self, scene, *, kernel="wendland_c2", ...)``: the options of the schema, keyword-only,
    for help(), inspect and the scene files' key list."""
    kind = inspect.Parameter.KEYWORD_ONLY
    return inspect.Signature(
        [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD),
         inspect.Parameter("scene", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=Scene)]
        + [inspect.Parameter(o.name, kind, default=o.default) for o in _options.OPTIONS]
    )


Simulation.__init__.__signature__ = _signature()


def _check_splitting(resolved: dict, n: int) -> None:
    """Fills in ``max_particles`` (four times the ``n`` particles the scene places) where
    ``split_spacing`` is given, and refuses a cap that has nothing to cap."""
    cap = resolved["max_particles"]
    if not splits(resolved):
        if cap is not None:
            raise ValueError(
                f"max_particles={cap} caps particle splitting, which is off: pass "
                "split_spacing (e.g. 1.5) to split stretched particles, or drop max_particles"
            )
        return
    if cap is None:
        resolved["max_particles"] = 4 * n
    elif cap <= n:
        raise ValueError(
            f"max_particles={cap} leaves no room to split: the scene places {n} particles "
            f"already; give more than {n} (the default is four times as many, {4 * n})"
        )
