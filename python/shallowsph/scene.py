"""Scenes: the physical domain, the initial water state and what closes each side."""

from __future__ import annotations

import math
import os
from typing import Callable, Mapping, Optional, Sequence

import numpy as np

from . import _toml
from ._checks import field as _field, is_number, number
from .layers import BOUNDARY_KINDS, SIDES, AbsorbingLayer
from .terrain import Manning, field_raster, sample
from .waves import MIN_POINTS_PER_WAVELENGTH, WaveField, _Wave

__all__ = ["Scene"]

#: Peak memory of a simulation per particle [bytes], an upper bound of what bench/run.py
#: measured (BENCHMARKS.md), with the Python-side arrays of the initial state.
BYTES_PER_PARTICLE = {1: 600, 2: 800}


#: Memory limits of a Linux control group (v2, v1), relative to /sys/fs/cgroup.
CGROUP_LIMITS = ("memory.max", "memory/memory.limit_in_bytes")


def _cgroup_limit(root: str = "/sys/fs/cgroup") -> Optional[int]:
    """The memory limit of this process's control group (a container's), or None."""
    paths = []
    try:
        with open("/proc/self/cgroup", encoding="ascii") as f:
            for entry in f.read().split():
                _, controllers, group = entry.split(":", 2)
                if controllers == "":  # v2
                    paths.append(os.path.join(root, group.lstrip("/"), "memory.max"))
                elif "memory" in controllers.split(","):  # v1
                    paths.append(os.path.join(root, "memory", group.lstrip("/"),
                                              "memory.limit_in_bytes"))
    except (OSError, ValueError):
        pass
    paths += [os.path.join(root, limit) for limit in CGROUP_LIMITS]
    for path in paths:
        try:
            with open(path, encoding="ascii") as f:
                text = f.read().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 1 << 60:  # "max", or v1's "no limit" of 2^63
            return int(text)
    return None


def _physical_memory() -> int:
    """The memory this process may use: the machine's, or less if a control group (a
    container) or an address-space limit (ulimit -v) says so."""
    limits = []
    try:
        limits.append(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # not POSIX: do not refuse on a guess
        limits.append(1 << 62)
    group = _cgroup_limit()
    if group is not None:
        limits.append(group)
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY:
            limits.append(soft)
    except (ImportError, OSError, ValueError):
        pass
    return min(limits)


#: Most particles along one axis: far beyond any memory (the memory check refuses a scene
#: long before), it keeps the counts' arithmetic exact.
MAX_PER_AXIS = 1e15

#: Over a bed, a particle's smoothing length grows with its volume up to this many times the
#: lattice's (the water can thin towards zero depth at a front or a receding shoreline).
#: Measured on Ritter's dam break at dx = 0.005 (docs/coast.md): 4x stalled the front's tip
#: (depth error 0.57 %, not converging), 8x 0.22 %, 16x 0.11 %, unlimited 0.13 % with the
#: leading particle's h 36x the lattice's.
MAX_SMOOTHING_GROWTH = 16.0

#: Lattice points nearer the shoreline than this fraction of a spacing are left dry.
SHORE_GAP = 0.1

#: Thinnest absorbing layer, in particle spacings (measured: one particle diverged within
#: 5 s, two ran; three leaves a margin).
MIN_LAYER_PARTICLES = 3
#: ... and a generating one (docs/wave-tank.md, "Width").
MIN_GENERATING_LAYER_PARTICLES = 6


def _positive(name: str, value) -> float:
    return number(name, value, low=0.0, low_open=True)


class Scene:
    """A shallow-water scene: domain, still-water depth, initial state and boundaries.

    Particles are laid on a regular lattice at cell centres, ``lo + (i + 1/2) spacing``, each
    standing for the water column over its cell.

    Parameters
    ----------
    lo, hi : sequence of float
        Corners of the physical domain [m]; their length (1 or 2) sets the dimension.
    dx : float
        Initial particle spacing [m]. Along each axis the spacing is adjusted to
        ``(hi - lo) / round((hi - lo) / dx)`` so a whole number of particles fits
        (see :attr:`spacing`).
    depth : float or callable, default 1.0
        Still-water depth H [m] over a flat bed, a constant or ``p -> (N,)`` with ``p`` of
        shape ``(N, dim)``. A varying ``depth`` is a tilted water surface over a flat bed (the
        reference level of ``eta`` and of the wave energy): it starts a flow where it varies.
        For ground that varies, give ``bed`` and ``level`` instead.
    bed : float, callable or Bathymetry, optional
        Bed elevation z_b [m], up positive: a number, ``p -> (N,)`` (sampled once onto a
        raster of half the particle spacing) or a :class:`~shallowsph.Bathymetry` raster
        covering the computational box (layers included). The water depth is then
        ``level + eta - bed``; particles are placed only where it is positive (a dry bed
        holds none), and the shoreline moves with the flow. Needs the default scheme.
    level : float, default 0.0
        Still-water surface elevation [m], with ``bed``.
    friction : Manning, optional
        Bed friction, e.g. ``ss.Manning(0.012)``; default none.
    eta : float or callable, optional
        Initial surface elevation above the still water [m], ``p -> (N,)``; default flat.
        The initial water depth is ``depth + eta`` (``level + eta - bed`` over a bed) and must
        be positive everywhere on a flat bed.
    velocity : callable, optional
        Initial depth-averaged velocity [m/s], ``p -> (N, dim)``; default at rest.
    boundaries : mapping, optional
        Per side (``"x-"``, ``"x+"``, and in 2D ``"y-"``, ``"y+"``): ``"wall"`` (reflecting,
        free slip), ``"periodic"`` (both sides of an axis), or an
        :class:`~shallowsph.AbsorbingLayer`, added outside the domain on that side. Omitted
        sides are walls.
    gravity : float, default 9.81
        Gravitational acceleration g [m/s^2].
    corners : {"sum", "max"}, default "sum"
        How sigma combines where two layers meet in a 2D corner.

    Examples
    --------
    >>> import numpy as np, shallowsph as ss
    >>> scene = ss.Scene(lo=(0.0,), hi=(10.0,), dx=0.1, depth=1.0,
    ...                  eta=lambda p: 0.01 * np.exp(-((p[:, 0] - 5.0) / 1.0) ** 2))
    >>> scene.dim, scene.n_particles
    (1, 100)
    """

    def __init__(
        self,
        lo: Sequence[float],
        hi: Sequence[float],
        dx: float,
        depth: float | Callable[[np.ndarray], np.ndarray] | None = None,
        eta: Optional[float | Callable[[np.ndarray], np.ndarray]] = None,
        velocity: Optional[Callable[[np.ndarray], np.ndarray]] = None,
        boundaries: Optional[Mapping[str, object]] = None,
        gravity: float = 9.81,
        corners: str = "sum",
        bed=None,
        level: Optional[float] = None,
        friction: Optional[Manning] = None,
    ):
        lo = self._corner("lo", lo)
        hi = self._corner("hi", hi)
        if len(lo) != len(hi):
            raise ValueError(f"`lo` and `hi` must have the same length, got {len(lo)} and {len(hi)}")
        if len(lo) not in (1, 2):
            raise ValueError(f"the dimension (length of `lo`) must be 1 or 2, got {len(lo)}")
        for a, (l, h) in enumerate(zip(lo, hi)):
            if not l < h:
                raise ValueError(f"need lo < hi on every axis; axis {a} has lo = {l}, hi = {h}")
        self.lo, self.hi = lo, hi
        self.dim = len(lo)
        self.dx = _positive("dx", dx)
        self.gravity = _positive("gravity", gravity)
        if bed is not None and depth is not None:
            raise ValueError(
                "give either `depth` (the still depth over a flat bed) or `bed` with `level` "
                "(the bed elevation and the still-water surface): the depth follows from them"
            )
        if bed is None and level is not None:
            raise ValueError("`level` is the still-water surface over a `bed`; give `bed` too, "
                             "or `depth` alone for a flat bed")
        if friction is not None and not isinstance(friction, Manning):
            raise TypeError(f"`friction` must be a shallowsph.Manning, got {friction!r}")
        if depth is None:
            depth = 1.0
        if not callable(depth):
            _positive("depth", depth)
        self.depth = depth
        self.bed = bed
        self.level = None if bed is None else number("level", 0.0 if level is None else level)
        self.friction = friction
        self.eta = eta
        self.velocity = velocity
        self.boundaries = self._boundaries(boundaries)
        if len({(layer.split, layer.tangential, layer.filter, layer.drift, layer.drift_time)
                for layer in self.layers.values()}) > 1:
            raise ValueError(
                "`boundaries`: all absorbing layers of a scene must share one `split`, "
                "`tangential`, `filter`, `drift` and `drift_time` setting"
            )
        if corners not in ("sum", "max"):
            raise ValueError(f"`corners` must be 'sum' or 'max', got {corners!r}")
        self.corners = corners
        counts = []
        for a in range(self.dim):
            length = hi[a] - lo[a]
            if length < self.dx * 0.5:
                raise ValueError(
                    f"`dx` = {self.dx:.3g} is larger than the domain along axis {a} "
                    f"({length:.3g} m)"
                )
            count = length / self.dx
            if not count < MAX_PER_AXIS:  # also an infinite length (hi - lo overflowed)
                raise ValueError(
                    f"`dx` = {self.dx:.3g} m would put {count:.3g} particles along axis {a} "
                    f"({length:.3g} m); increase `dx` or shrink the domain"
                )
            counts.append(max(1, int(round(count))))
        self.counts = tuple(counts)
        # Whole particle spacings of layer on the low and high side of each axis.
        self.layer_counts = tuple(
            tuple(self._layer_count(SIDES[a][s], self.spacing[a]) for s in range(2))
            for a in range(self.dim)
        )
        self._bed_raster = None
        if bed is not None:
            self._bed_raster = field_raster("bed", bed, self.box_lo, self.box_hi, min(self.spacing))
        self._manning_raster = None
        if friction is not None:
            def non_negative(values):
                if np.any(values < 0):
                    raise ValueError("`friction`: Manning's n must be >= 0 s/m^(1/3) "
                                     f"everywhere, got {float(np.min(values)):g}")
            self._manning_raster = field_raster("friction", friction.n, self.box_lo,
                                                self.box_hi, min(self.spacing), non_negative)
        self._wet = None
        n = math.prod(self.box_counts)
        needed = n * BYTES_PER_PARTICLE[self.dim]
        available = _physical_memory()
        if needed > available:
            raise ValueError(
                f"the scene would have {n:.3g} particles, needing about {needed / 2**30:.3g} "
                f"GiB of memory; this process may use {available / 2**30:.3g} GiB (the "
                "machine's, or a container's or ulimit's limit). Increase `dx` or shrink the "
                "domain"
            )
        if any(layer.incident is not None for layer in self.layers.values()):
            self.layer_specs()  # a wave the scene cannot carry is refused here, up front
            self._check_wave_fields()

    @classmethod
    def from_particles(
        cls,
        lo: Sequence[float],
        hi: Sequence[float],
        position,
        depth=None,
        velocity=None,
        area=None,
        boundaries: Optional[Mapping[str, object]] = None,
        gravity: float = 9.81,
        bed=None,
        level: Optional[float] = None,
        friction: Optional[Manning] = None,
    ) -> "Scene":
        """A scene from explicit particles instead of a lattice.

        Parameters
        ----------
        lo, hi : sequence of float
            Corners of the domain [m]; every particle must lie inside.
        position : array_like, shape (N, dim)
            Particle positions [m].
        depth : array_like, shape (N,)
            Water depth at each particle [m], > 0 (a dry bed holds no particle). Over a
            ``bed`` the surface at a particle is ``bed + depth``; the default there is the
            lake at rest, ``level - bed`` with the bed as the simulation samples it
            (:meth:`bed_at`), which must be > 0 at every particle. Required without a bed.
        velocity : array_like, shape (N, dim), optional
            Velocities [m/s]; default at rest.
        area : float or array_like, shape (N,), optional
            Bed area each particle stands for [m^dim] (dx^dim on a lattice); default: the box
            area divided by N. The water volume of a particle is ``depth * area``.
        boundaries, gravity
            As for :class:`Scene`.
        bed, level, friction : optional
            As for :class:`Scene`: the bed elevation z_b [m] (a number, a callable
            ``(M, dim) -> (M,)`` or a :class:`Bathymetry`), the still-water surface the
            diagnostics and output measure the surface from [m] (default 0), and
            :class:`Manning` friction. Without ``bed`` the bed is flat at 0.
        """
        lo_t = cls._corner("lo", lo)
        position = np.ascontiguousarray(position, dtype=np.float64)
        dim = len(lo_t)
        if position.ndim != 2 or position.shape[1] != dim or len(position) == 0:
            raise ValueError(f"`position` must have shape (N, {dim}) with N >= 1, got {position.shape}")
        n = len(position)
        box = math.prod(h - l for l, h in zip(lo_t, cls._corner("hi", hi)))
        area = np.broadcast_to(np.asarray(box / n if area is None else area, dtype=np.float64), (n,))
        if not np.all(np.isfinite(area) & (area > 0)):
            raise ValueError("`area` must be finite and > 0")
        dx = float(np.mean(area) ** (1.0 / dim))
        if bed is None and level is not None:
            raise ValueError("`level` is the still-water surface over a `bed`; give `bed` too")
        ground = dict(depth=1.0) if bed is None else dict(bed=bed, level=level)
        scene = cls(lo, hi, dx=dx, boundaries=boundaries, gravity=gravity, friction=friction,
                    **ground)
        if scene.layers:
            raise ValueError(
                "`boundaries`: absorbing layers need the lattice a Scene lays out; "
                "Scene.from_particles takes walls and periodic sides only"
            )
        if depth is None:
            if bed is None:
                raise ValueError("`depth` is required without a `bed` (the water depth at each "
                                 "particle [m])")
            depth = scene.level - scene.bed_at(position)
            if not np.all(depth > 0):
                bad = int(np.flatnonzero(~(depth > 0))[0])
                raise ValueError(
                    f"`position` {position[bad].tolist()} is on dry ground: the bed there "
                    f"stands at or above `level` ({scene.level:g} m); give only wet particles, "
                    "or their `depth`")
        depth = _field("depth", np.asarray(depth, dtype=np.float64), position, (n,))
        if not np.all(depth > 0):
            raise ValueError("`depth` must be > 0 at every particle (a dry bed holds no "
                             "particle)")
        inside = np.all((position >= np.array(scene.lo)) & (position <= np.array(scene.hi)), axis=1)
        if not np.all(inside):
            bad = int(np.flatnonzero(~inside)[0])
            raise ValueError(f"`position` {position[bad].tolist()} lies outside [lo, hi]")
        velocity = _field("velocity", 0.0 if velocity is None else velocity, position, (n, dim))
        scene._particles = {
            "position": position,
            "velocity": velocity,
            "depth": np.ascontiguousarray(depth),
            "area": np.ascontiguousarray(area),
        }
        if bed is None:
            scene.depth = float(np.median(depth))
        return scene

    @classmethod
    def from_toml(cls, source) -> "Scene":
        """The scene of a TOML scene file (a path or the TOML text); see
        :mod:`shallowsph.scenefile` for the schema.

        Raises
        ------
        shallowsph.scenefile.SceneFileError
            If the text is not TOML or breaks the schema; the message names the key.
        """
        text, path = _toml.read_source(source)
        return _toml.read(text, cls, path=path)[0]

    def to_toml(self, path=None) -> str:
        """The scene as scene-file TOML text, also written to ``path`` if given.

        Only scenes whose fields are numbers or shapes (:func:`shallowsph.shape`) can be
        written; a Python function (a lambda) raises
        :class:`~shallowsph.scenefile.SceneFileError`.
        """
        text = _toml.dumps(self)
        if path is not None:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        return text

    @staticmethod
    def _corner(name: str, value) -> tuple:
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise TypeError(f"`{name}` must be a sequence of numbers such as (0.0, 10.0), got "
                            f"{value!r}")
        values = tuple(value)
        for v in values:
            if not is_number(v):
                raise TypeError(f"`{name}` must be a sequence of numbers, got {value!r}")
        return tuple(number(f"{name}[{i}]", v) for i, v in enumerate(values))

    def _boundaries(self, boundaries) -> dict:
        names = [s for axis in SIDES[: self.dim] for s in axis]
        out = {s: "wall" for s in names}
        if boundaries is None:
            return out
        if not isinstance(boundaries, Mapping):
            raise TypeError(f"`boundaries` must be a dict of side -> kind, got {boundaries!r}")
        for side, kind in boundaries.items():
            if side not in names:
                raise ValueError(f"`boundaries` has an unknown side {side!r}; sides are {names}")
            if isinstance(kind, AbsorbingLayer):
                out[side] = kind
                continue
            if not isinstance(kind, str) or kind not in BOUNDARY_KINDS:
                raise ValueError(
                    f"`boundaries[{side!r}]` must be one of {BOUNDARY_KINDS} or an "
                    f"AbsorbingLayer, got {kind!r}"
                )
            out[side] = kind
        for low, high in SIDES[: self.dim]:
            for a, b in ((low, high), (high, low)):
                if isinstance(out[a], AbsorbingLayer) and out[b] == "periodic":
                    raise ValueError(
                        f"`boundaries[{a!r}]` is an absorbing layer but {b!r} is periodic; a "
                        "periodic axis has no open side to absorb at"
                    )
            if (out[low] == "periodic") != (out[high] == "periodic"):
                raise ValueError(
                    f"`boundaries`: {low!r} is {out[low]!r} but {high!r} is {out[high]!r}; "
                    "an axis is periodic on both sides or on neither"
                )
        return out

    @property
    def spacing(self) -> tuple:
        """Actual particle spacing along each axis [m] (for explicit particles: the mean)."""
        if self._particles is not None:
            return (self.dx,) * self.dim
        return tuple((h - l) / n for l, h, n in zip(self.lo, self.hi, self.counts))

    def _layer_count(self, side: str, spacing: float) -> int:
        layer = self.boundaries[side]
        if not isinstance(layer, AbsorbingLayer):
            return 0
        count = int(round(layer.width / spacing))
        if layer.incident is not None and count < MIN_GENERATING_LAYER_PARTICLES:
            raise ValueError(
                f"`boundaries[{side!r}].width` = {layer.width} m is {count} particle spacing(s) "
                f"of {spacing:g} m; a generating layer needs at least "
                f"{MIN_GENERATING_LAYER_PARTICLES}: in a flume a maker 3 spacings wide sent "
                "1.8 % too much and the tank reflected 1.3 % (0.2 % and 0.006 % at 6; "
                "bench/flume_width.py). Widen the layer (its width in wavelengths hardly "
                "matters) or refine `dx`"
            )
        if count < MIN_LAYER_PARTICLES:
            raise ValueError(
                f"`boundaries[{side!r}].width` = {layer.width} m is {count} particle spacing(s) "
                f"of {spacing:g} m; a layer needs at least {MIN_LAYER_PARTICLES}: in a thinner "
                "one the water the sink stops piles its particles against the outer wall and "
                "the run diverges. Widen the layer (two wave widths absorb best) or refine `dx`"
            )
        return count

    @property
    def layers(self) -> dict:
        """The absorbing layers, by side."""
        return {s: b for s, b in self.boundaries.items() if isinstance(b, AbsorbingLayer)}

    @property
    def box_lo(self) -> tuple:
        """Low corner of the computational box, layers included [m]."""
        return tuple(l - n[0] * s for l, n, s in zip(self.lo, self.layer_counts, self.spacing))

    @property
    def box_hi(self) -> tuple:
        """High corner of the computational box, layers included [m]."""
        return tuple(h + n[1] * s for h, n, s in zip(self.hi, self.layer_counts, self.spacing))

    @property
    def box_counts(self) -> tuple:
        """Particles along each axis, layers included."""
        return tuple(c + n[0] + n[1] for c, n in zip(self.counts, self.layer_counts))

    @property
    def n_particles(self) -> int:
        """Number of particles, layers included (over a bed, the wet lattice points)."""
        if self._particles is not None:
            return len(self._particles["position"])
        if self.bed is not None:
            return len(self.initial_state()["position"])
        return math.prod(self.box_counts)

    def terrain(self, smoothing: float = 1.3) -> Optional[dict]:
        """The bed and friction rasters as the core takes them (None for neither), and over
        a bed the largest smoothing length a thinning particle may grow to,
        :data:`MAX_SMOOTHING_GROWTH` times the lattice's, ``smoothing * dx``."""
        if self._bed_raster is None and self._manning_raster is None:
            return None
        limit = None
        if self._bed_raster is not None:
            limit = MAX_SMOOTHING_GROWTH * smoothing * min(self.spacing)
        return {"bed": self._bed_raster, "manning": self._manning_raster,
                "max_smoothing": limit}

    def bed_at(self, points) -> np.ndarray:
        """Bed elevation z_b at ``points`` (M, dim) [m], as the simulation samples it (0 over
        a flat bed given by ``depth``)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, self.dim)
        if self._bed_raster is None:
            return np.zeros(len(points))
        return sample(self._bed_raster, points)

    _particles = None

    def lattice(self) -> np.ndarray:
        """Particle positions, shape ``(N, dim)`` [m], x varying fastest."""
        if self._particles is not None:
            return self._particles["position"].copy()
        axes = [
            l + (np.arange(n) + 0.5) * s
            for l, n, s in zip(self.box_lo, self.box_counts, self.spacing)
        ]
        grids = np.meshgrid(*axes, indexing="xy")
        return np.stack([g.ravel() for g in grids], axis=1)

    def still_depth(self, points: np.ndarray) -> np.ndarray:
        """Still-water depth H at ``points`` (M, dim) [m] (over a bed, ``level - bed``, 0
        where the bed stands above the level)."""
        if self.bed is not None:
            return np.maximum(self.level - self.bed_at(points), 0.0)
        return _field("depth", self.depth, points, (len(points),))

    def initial_state(self) -> dict:
        """The initial particle arrays: position, velocity, depth and area."""
        if self._particles is not None:
            return {k: v.copy() for k, v in self._particles.items()}
        if self._wet is not None:
            return {k: v.copy() for k, v in self._wet.items()}
        p = self.lattice()
        n = len(p)
        still = self.still_depth(p)
        inside = self.in_domain(p)
        eta = np.zeros(n)
        eta[inside] = _field("eta", 0.0 if self.eta is None else self.eta, p[inside], (int(inside.sum()),))
        depth = still + eta
        if self.bed is not None:
            state = self._wet_state(p, eta, inside)
            self._wet = state
            return {k: v.copy() for k, v in state.items()}
        if not np.all(depth > 0):
            bad = int(np.flatnonzero(~(depth > 0))[0])
            raise ValueError(
                f"the initial water depth `depth + eta` must be > 0 everywhere; it is "
                f"{depth[bad]} at {p[bad].tolist()} (dry beds are not modelled)"
            )
        velocity = np.zeros((n, self.dim))
        velocity[inside] = _field(
            "velocity", 0.0 if self.velocity is None else self.velocity, p[inside],
            (int(inside.sum()), self.dim),
        )
        # Layer particles start in the layer's outer state (still water by default).
        for spec in self.layer_specs():
            side = SIDES[spec["axis"]][int(spec["high"])]
            layer = self.layers[side]
            into = p[:, spec["axis"]] - spec["inner"] if spec["high"] else spec["inner"] - p[:, spec["axis"]]
            mask = into > 0
            if layer.depth_out is not None:
                depth[mask] = layer.depth_out
            velocity[mask] = spec["velocity_out"]
        area = np.full(n, math.prod(self.spacing))
        return {"position": p, "velocity": velocity, "depth": depth, "area": area}

    def _bed_rise(self, p: np.ndarray) -> np.ndarray:
        """The bed's rise over one particle spacing at ``p`` [m] (|grad z_b| dx, by central
        differences of the sampled bed)."""
        slope2 = np.zeros(len(p))
        for a, step in enumerate(self.spacing):
            offset = np.zeros(self.dim)
            offset[a] = 0.5 * step
            slope2 += (self.bed_at(p + offset) - self.bed_at(p - offset)) ** 2
        return np.sqrt(slope2)

    def _wet_state(self, p: np.ndarray, eta: np.ndarray, inside: np.ndarray) -> dict:
        """The particles of a scene over a bed: the lattice points where the water depth
        ``level + eta - bed`` is positive, with that depth."""
        depth = self.level + eta - self.bed_at(p)
        for spec in self.layer_specs():
            layer = self.layers[SIDES[spec["axis"]][int(spec["high"])]]
            into = p[:, spec["axis"]] - spec["inner"] if spec["high"] else spec["inner"] - p[:, spec["axis"]]
            mask = into > 0
            if layer.depth_out is not None:
                depth[mask] = layer.depth_out
        # A point nearer the shoreline than a tenth of a spacing (depth below a tenth of the
        # bed's rise over one spacing) is left dry: such a particle, a hundred times
        # shallower than its neighbours, is not resolved, and on a beach at rest it grew
        # from round-off (docs/coast.md).
        wet = depth > SHORE_GAP * self._bed_rise(p)
        if not np.any(wet):
            raise ValueError(
                f"no water: `level` ({self.level:g} m) plus `eta` lies below the bed "
                f"everywhere (the bed is {float(np.min(self.bed_at(p))):g} m at its lowest); "
                "raise `level` or lower the bed"
            )
        velocity = np.zeros((len(p), self.dim))
        if self.velocity is not None:
            velocity[inside] = _field("velocity", self.velocity, p[inside],
                                      (int(inside.sum()), self.dim))
        for spec in self.layer_specs():
            into = p[:, spec["axis"]] - spec["inner"] if spec["high"] else spec["inner"] - p[:, spec["axis"]]
            velocity[into > 0] = spec["velocity_out"]
        area = np.full(int(wet.sum()), math.prod(self.spacing))
        return {"position": np.ascontiguousarray(p[wet]),
                "velocity": np.ascontiguousarray(velocity[wet]),
                "depth": np.ascontiguousarray(depth[wet]), "area": area}

    def in_domain(self, points) -> np.ndarray:
        """Whether each of ``points`` (M, dim) lies in the physical domain [lo, hi]."""
        points = np.asarray(points, dtype=float)
        return np.all((points >= np.array(self.lo)) & (points <= np.array(self.hi)), axis=1)

    def layer_specs(self) -> list:
        """The layers as the core takes them: axis, side, inner edge, width and sink."""
        specs = []
        for side, layer in self.layers.items():
            axis = 0 if side[0] == "x" else 1
            high = side[1] == "+"
            count = self.layer_counts[axis][int(high)]
            width = count * self.spacing[axis]
            inner = self.hi[axis] if high else self.lo[axis]
            edge = np.array(self.hi if high else self.lo, dtype=float)[None, :]
            edge[0, axis] = inner
            if self.bed is not None and layer.depth_out is None:
                # Over a bed each particle relaxes to its own still depth; the profile's
                # scale is the deepest water along the inner edge.
                along = np.repeat(edge, 201, axis=0)
                for b in range(self.dim):
                    if b != axis:
                        along[:, b] = np.linspace(self.lo[b], self.hi[b], 201)
                depth_out = float(np.max(self.still_depth(along)))
                if not depth_out > 0:
                    raise ValueError(
                        f"`boundaries[{side!r}]`: the absorbing layer's inner edge is dry "
                        f"(the bed stands above `level` = {self.level:g} m all along it); put "
                        "layers where the water is"
                    )
            else:
                depth_out = layer.depth_out or float(self.still_depth(edge)[0])
            c = math.sqrt(self.gravity * depth_out)
            resized = AbsorbingLayer(width, profile=layer.profile, order=layer.order,
                                     sigma_max=layer.sigma_max, damp=layer.damp,
                                     depth_out=depth_out, velocity_out=layer.velocity_out,
                                     split=layer.split, tangential=layer.tangential,
                                     filter=layer.filter, drift=layer.drift,
                                     drift_time=layer.drift_time, incident=layer.incident)
            velocity_out = layer.velocity_out or (0.0,) * self.dim
            if len(velocity_out) != self.dim:
                raise ValueError(
                    f"`boundaries[{side!r}].velocity_out` must have {self.dim} components, "
                    f"got {velocity_out}"
                )
            if velocity_out[axis] != 0.0:
                raise ValueError(
                    f"`boundaries[{side!r}].velocity_out` must have no component normal to the "
                    "layer: its outer edge is a wall, which no current can cross"
                )
            incident = None
            if isinstance(layer.incident, _Wave):
                incident = [self._incident_spec(side, layer.incident, axis, high, inner,
                                                width, depth_out)]
            specs.append(dict(
                axis=axis, high=high, inner=inner, width=width, profile=layer.profile,
                order=layer.order, sigma_max=resized.resolved_sigma_max(c, self.dim), c=c,
                depth_out=depth_out, velocity_out=list(velocity_out), damp=layer.damp,
                incident=incident,  # None for a callable: wave_fields() attaches it
            ))
        return specs

    def wave_fields(self) -> dict:
        """The generating layers whose wave is a callable, as the core calls them: {index in
        :meth:`layer_specs`: :class:`~shallowsph.waves.WaveField`}."""
        return {k: WaveField(layer.incident, side, self.dim)
                for k, (side, layer) in enumerate(self.layers.items())
                if layer.incident is not None and not isinstance(layer.incident, _Wave)}

    def _check_wave_fields(self) -> None:
        """Calls each callable incident wave once, at t = 0 on points across its layer, so that
        one that fails or returns the wrong shape is refused here rather than mid-run."""
        for field in self.wave_fields().values():
            side = field.side
            axis, high = (0 if side[0] == "x" else 1), side[1] == "+"
            lo = np.array(self.box_lo, dtype=float)
            hi = np.array(self.box_hi, dtype=float)
            if high:
                lo[axis] = self.hi[axis]
            else:
                hi[axis] = self.lo[axis]
            axes = [np.linspace(a, b, 7) for a, b in zip(lo, hi)]
            points = np.ascontiguousarray(
                np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1))
            try:
                field(points, 0.0)
            except Exception as exc:
                raise ValueError(
                    f"`boundaries[{side!r}].incident` failed when called on {len(points)} points "
                    f"of its layer at t = 0 ({type(exc).__name__}: {exc}); it must take "
                    "(points (M, dim) [m], t [s]) and return (eta (M,) [m], velocity (M, dim) "
                    "[m/s])"
                ) from exc

    def _incident_spec(self, side, wave, axis, high, inner, width, depth_out) -> dict:
        """The core's spec of the wave the layer on ``side`` generates, checked against the
        scene: one that the particles resolve and that points into the domain."""
        where = f"`boundaries[{side!r}].incident`"
        c = math.sqrt(self.gravity * depth_out)
        shortest = c * wave.shortest_period
        if shortest < MIN_POINTS_PER_WAVELENGTH * self.spacing[axis]:
            raise ValueError(
                f"{where}: its shortest wave, {shortest:.3g} m long (period "
                f"{wave.shortest_period:.3g} s in {depth_out:g} m of water), spans fewer than "
                f"{MIN_POINTS_PER_WAVELENGTH} particle spacings ({self.spacing[axis]:g} m): "
                "the particles cannot carry it; use dx <= "
                f"{shortest / MIN_POINTS_PER_WAVELENGTH:.3g} m or a longer period"
            )
        amplitudes, _, directions, _ = wave.components()
        if self.dim == 1 and np.any(directions != 0.0):
            raise ValueError(f"{where}: in 1D a wave can only travel along x (direction = 0)")
        amplitude = float(np.sum(amplitudes))
        if amplitude >= depth_out:
            raise ValueError(
                f"{where}: its crest (sum of amplitudes {amplitude:g} m) reaches the still "
                f"depth {depth_out:g} m, so its troughs would dry the bed; a linear wave needs "
                "amplitude << depth"
            )
        # The reference point: the middle of the layer's inner edge.
        origin = [0.5 * (a + b) for a, b in zip(self.lo, self.hi)]
        origin[axis] = inner
        inward = [[0.0, math.pi], [0.5 * math.pi, -0.5 * math.pi]][axis][int(high)]
        return wave.spec(inward, origin, self.dim, self.gravity)

    def __repr__(self) -> str:
        return (
            f"Scene(lo={self.lo}, hi={self.hi}, dx={self.dx}, dim={self.dim}, "
            f"n_particles={self.n_particles}, boundaries={self.boundaries})"
        )
