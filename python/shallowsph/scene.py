"""Scenes: the physical domain, the initial water state and what closes each side."""

from __future__ import annotations

import math
from typing import Callable, Mapping, Optional, Sequence

import numpy as np

__all__ = ["Scene"]

#: Side names per axis, low side first.
SIDES = (("x-", "x+"), ("y-", "y+"))
BOUNDARY_KINDS = ("wall", "periodic")


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"`{name}` must be a number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"`{name}` must be a finite number > 0, got {value}")
    return value


def _field(name: str, f, points: np.ndarray, shape: tuple) -> np.ndarray:
    """Evaluates an initial-condition callable (or broadcasts a constant) and checks it."""
    if callable(f):
        try:
            value = f(points.copy())
        except Exception as exc:  # the user's function failed: say which argument it was
            raise ValueError(f"`{name}` raised {type(exc).__name__}: {exc}") from exc
    else:
        value = f
    try:
        value = np.broadcast_to(np.asarray(value, dtype=np.float64), shape)
    except (ValueError, TypeError) as exc:
        got = np.shape(value)
        raise ValueError(f"`{name}` must give an array of shape {shape}, got {got}") from exc
    if not np.all(np.isfinite(value)):
        bad = int(np.flatnonzero(~np.isfinite(value.reshape(shape[0], -1)).any(axis=1))[0])
        raise ValueError(f"`{name}` is not finite at the point {points[bad].tolist()}")
    return np.ascontiguousarray(value)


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
        Still-water depth H [m], a constant or ``p -> (N,)`` with ``p`` of shape ``(N, dim)``.
    eta : float or callable, optional
        Initial surface elevation above the still water [m], ``p -> (N,)``; default flat.
        The initial water depth is ``depth + eta`` and must be positive everywhere.
    velocity : callable, optional
        Initial depth-averaged velocity [m/s], ``p -> (N, dim)``; default at rest.
    boundaries : mapping, optional
        Per side (``"x-"``, ``"x+"``, and in 2D ``"y-"``, ``"y+"``): ``"wall"`` (reflecting,
        free slip) or ``"periodic"`` (both sides of an axis). Omitted sides are walls.
    gravity : float, default 9.81
        Gravitational acceleration g [m/s^2].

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
        depth: float | Callable[[np.ndarray], np.ndarray] = 1.0,
        eta: Optional[float | Callable[[np.ndarray], np.ndarray]] = None,
        velocity: Optional[Callable[[np.ndarray], np.ndarray]] = None,
        boundaries: Optional[Mapping[str, object]] = None,
        gravity: float = 9.81,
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
        if not callable(depth):
            _positive("depth", depth)
        self.depth = depth
        self.eta = eta
        self.velocity = velocity
        self.boundaries = self._boundaries(boundaries)
        counts = []
        for a in range(self.dim):
            length = hi[a] - lo[a]
            if length < self.dx * 0.5:
                raise ValueError(
                    f"`dx` = {self.dx} is larger than the domain along axis {a} ({length} m)"
                )
            counts.append(max(1, int(round(length / self.dx))))
        self.counts = tuple(counts)
        n = math.prod(counts)
        if n > 50_000_000:
            raise ValueError(
                f"the scene would have {n:,} particles (about {n * 500 / 2**30:.0f} GiB); "
                "increase `dx` or shrink the domain"
            )

    @classmethod
    def from_particles(
        cls,
        lo: Sequence[float],
        hi: Sequence[float],
        position,
        depth,
        velocity=None,
        area=None,
        boundaries: Optional[Mapping[str, object]] = None,
        gravity: float = 9.81,
    ) -> "Scene":
        """A scene from explicit particles instead of a lattice.

        Parameters
        ----------
        lo, hi : sequence of float
            Corners of the domain [m]; every particle must lie inside.
        position : array_like, shape (N, dim)
            Particle positions [m].
        depth : array_like, shape (N,)
            Water depth at each particle [m], > 0.
        velocity : array_like, shape (N, dim), optional
            Velocities [m/s]; default at rest.
        area : float or array_like, shape (N,), optional
            Bed area each particle stands for [m^dim] (dx^dim on a lattice); default: the box
            area divided by N. The water volume of a particle is ``depth * area``.
        boundaries, gravity
            As for :class:`Scene`.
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
        scene = cls(lo, hi, dx=dx, depth=1.0, boundaries=boundaries, gravity=gravity)
        depth = _field("depth", np.asarray(depth, dtype=np.float64), position, (n,))
        if not np.all(depth > 0):
            raise ValueError("`depth` must be > 0 at every particle (dry beds are not modelled)")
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
        scene.counts = (n,)
        scene.depth = float(np.median(depth))
        return scene

    @staticmethod
    def _corner(name: str, value) -> tuple:
        try:
            values = tuple(float(v) for v in value)
        except TypeError as exc:
            raise TypeError(f"`{name}` must be a sequence of numbers, got {value!r}") from exc
        for v in values:
            if not math.isfinite(v):
                raise ValueError(f"`{name}` must be finite, got {value!r}")
        return values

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
            if not isinstance(kind, str) or kind not in BOUNDARY_KINDS:
                raise ValueError(
                    f"`boundaries[{side!r}]` must be one of {BOUNDARY_KINDS}, got {kind!r}"
                )
            out[side] = kind
        for low, high in SIDES[: self.dim]:
            if (out[low] == "periodic") != (out[high] == "periodic"):
                raise ValueError(
                    f"`boundaries`: {low!r} is {out[low]!r} but {high!r} is {out[high]!r}; "
                    "an axis is periodic on both sides or on neither"
                )
        return out

    @property
    def spacing(self) -> tuple:
        """Actual particle spacing along each axis [m] (for explicit particles: the mean)."""
        if getattr(self, "_particles", None) is not None:
            return (self.dx,) * self.dim
        return tuple((h - l) / n for l, h, n in zip(self.lo, self.hi, self.counts))

    @property
    def n_particles(self) -> int:
        """Number of particles."""
        return math.prod(self.counts)

    _particles = None

    def lattice(self) -> np.ndarray:
        """Particle positions, shape ``(N, dim)`` [m], x varying fastest."""
        axes = [l + (np.arange(n) + 0.5) * s for l, n, s in zip(self.lo, self.counts, self.spacing)]
        grids = np.meshgrid(*axes, indexing="xy")
        return np.stack([g.ravel() for g in grids], axis=1)

    def still_depth(self, points: np.ndarray) -> np.ndarray:
        """Still-water depth H at ``points`` (M, dim) [m]."""
        return _field("depth", self.depth, points, (len(points),))

    def initial_state(self) -> dict:
        """The initial particle arrays: position, velocity, depth and area."""
        if getattr(self, "_particles", None) is not None:
            return {k: v.copy() for k, v in self._particles.items()}
        p = self.lattice()
        n = len(p)
        still = self.still_depth(p)
        eta = _field("eta", 0.0 if self.eta is None else self.eta, p, (n,))
        depth = still + eta
        if not np.all(depth > 0):
            bad = int(np.flatnonzero(~(depth > 0))[0])
            raise ValueError(
                f"the initial water depth `depth + eta` must be > 0 everywhere; it is "
                f"{depth[bad]} at {p[bad].tolist()} (dry beds are not modelled)"
            )
        velocity = _field("velocity", 0.0 if self.velocity is None else self.velocity, p, (n, self.dim))
        area = np.full(n, math.prod(self.spacing))
        return {"position": p, "velocity": velocity, "depth": depth, "area": area}

    def __repr__(self) -> str:
        return (
            f"Scene(lo={self.lo}, hi={self.hi}, dx={self.dx}, dim={self.dim}, "
            f"n_particles={self.n_particles}, boundaries={self.boundaries})"
        )
