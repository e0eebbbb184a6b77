"""The ground under the water: bathymetry rasters and bed friction.

A scene's ``bed`` (and a gridded Manning ``n``) reaches the core as a *raster*: values on a
regular grid, bilinear between its nodes and flat beyond its edges. A number is a raster of
one node; a callable is sampled once onto a grid of half the particle spacing covering the
computational box (layers included); a :class:`Bathymetry` is its own grid. Nothing calls
Python while a simulation runs.
"""

from __future__ import annotations

import math
from typing import Callable, Optional, Sequence

import numpy as np

from . import _checks
from ._checks import is_number, number

__all__ = ["Bathymetry", "Manning"]

#: A callable field is sampled at this fraction of the particle spacing (bilinear error
#: (spacing)^2 |z''| / 8: 1/16 of the particles' own dx^2 scale).
SAMPLING = 0.5

#: Relative tolerance on a raster's node spacing being uniform.
UNIFORM = 1e-6


def _axis(name: str, values) -> np.ndarray:
    a = np.asarray(values, dtype=np.float64)
    if a.ndim != 1 or len(a) < 2:
        raise ValueError(f"`{name}` must be a 1-D array of at least 2 node coordinates, got "
                         f"shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"`{name}` must be finite")
    step = np.diff(a)
    if not (np.all(step > 0) or np.all(step < 0)):
        raise ValueError(f"`{name}` must be strictly increasing (or decreasing)")
    if np.max(np.abs(step - step[0])) > UNIFORM * abs(step[0]):
        raise ValueError(
            f"`{name}` must be evenly spaced (a regular raster); its spacing varies from "
            f"{np.min(np.abs(step)):g} to {np.max(np.abs(step)):g}. Resample it onto a regular "
            "grid first (e.g. xarray's .interp)"
        )
    return a


class Bathymetry:
    """A bed elevation raster: ``elevation`` [m, up positive] at the nodes of a regular grid,
    bilinear between them, flat beyond its edges.

    Parameters
    ----------
    x : array_like, shape (nx,)
        Node coordinates along x [m], evenly spaced (increasing or decreasing).
    y : array_like, shape (ny,), optional
        Node coordinates along y [m] for a 2D raster.
    elevation : array_like, shape (nx,) in 1D, (ny, nx) in 2D
        Bed elevation at the nodes [m]; rows follow ``y``, as in xarray and GIS rasters.

    Examples
    --------
    >>> import numpy as np, shallowsph as ss
    >>> x = np.linspace(0.0, 40.0, 401)
    >>> beach = ss.Bathymetry(x=x, elevation=np.maximum(0.0, (x - 10.0) / 20.0))
    >>> float(beach.at(np.array([[20.0]]))[0])
    0.5
    """

    def __init__(self, x, y=None, *, elevation):
        xs = _axis("x", x)
        ys = None if y is None else _axis("y", y)
        z = np.asarray(elevation)
        if z.dtype.kind not in "iuf":
            raise TypeError(f"`elevation` must be real numbers, got an array of {z.dtype}")
        z = z.astype(np.float64)
        shape = (len(xs),) if ys is None else (len(ys), len(xs))
        if z.shape != shape:
            raise ValueError(f"`elevation` must have shape {shape} (len(y), len(x)), got {z.shape}")
        if not np.all(np.isfinite(z)):
            bad = np.argwhere(~np.isfinite(z))[0].tolist()
            raise ValueError(f"`elevation` is not finite at node {bad}; fill the raster's gaps "
                             "(no-data values) before using it as a bed")
        # Store increasing axes.
        if xs[1] < xs[0]:
            xs, z = xs[::-1], z[..., ::-1]
        if ys is not None and ys[1] < ys[0]:
            ys, z = ys[::-1], z[::-1, :]
        self.x, self.y, self.elevation = xs, ys, np.ascontiguousarray(z)

    @property
    def dim(self) -> int:
        """1 or 2."""
        return 1 if self.y is None else 2

    @classmethod
    def from_dataarray(cls, da, x: str = "x", y: str = "y") -> "Bathymetry":
        """A raster from an xarray DataArray with coordinates ``x`` (and ``y``) [m]."""
        dims = [d for d in (y, x) if d in da.dims]
        if x not in da.dims:
            raise ValueError(f"the DataArray has no dimension {x!r}; its dimensions are "
                             f"{list(da.dims)} (pass x=..., y=... to name them)")
        if da.ndim == 2 and y not in da.dims:
            raise ValueError(f"the DataArray has no dimension {y!r}; its dimensions are "
                             f"{list(da.dims)}")
        if da.ndim == 1:
            return cls(x=da[x].values, elevation=da.values)
        return cls(x=da[x].values, y=da[y].values, elevation=da.transpose(*dims).values)

    @classmethod
    def from_netcdf(cls, path, variable: str, x: str = "x", y: str = "y") -> "Bathymetry":
        """A raster from the variable ``variable`` of a NetCDF file (needs xarray)."""
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover - the io extra
            raise ImportError("Bathymetry.from_netcdf needs xarray: pip install 'shallowsph[io]'") from exc
        with xr.open_dataset(path) as ds:
            if variable not in ds:
                raise ValueError(f"{str(path)!r} has no variable {variable!r}; it has "
                                 f"{list(ds.data_vars)}")
            return cls.from_dataarray(ds[variable].load(), x=x, y=y)

    def raster(self) -> tuple:
        """``(origin, spacing, shape, values)`` as the core takes it (x fastest)."""
        axes = [self.x] if self.y is None else [self.x, self.y]
        origin = [float(a[0]) for a in axes]
        spacing = [float(a[1] - a[0]) for a in axes]
        shape = [len(a) for a in axes]
        return origin, spacing, shape, self.elevation.ravel()

    def covers(self, lo: Sequence[float], hi: Sequence[float]) -> bool:
        """Whether the raster spans the box [lo, hi]."""
        axes = [self.x] if self.y is None else [self.x, self.y]
        tol = [1e-9 * max(1.0, abs(a[-1] - a[0])) for a in axes]
        return all(a[0] <= l + t and a[-1] >= h - t for a, l, h, t in zip(axes, lo, hi, tol))

    def at(self, points) -> np.ndarray:
        """The elevation at ``points`` (M, dim) [m], as the core samples it."""
        return sample(self.raster(), points)

    def __repr__(self) -> str:
        shape = self.elevation.shape
        return f"Bathymetry(dim={self.dim}, nodes={shape}, x=[{self.x[0]:g}, {self.x[-1]:g}])"


class Manning:
    """Manning's bed friction, dv/dt = -g n^2 |v| v / A^(4/3).

    Integrated exactly over each step (it never reverses a flow and stays stable as the depth
    goes to zero).

    Parameters
    ----------
    n : float, callable or Bathymetry
        Manning's roughness n [s/m^(1/3)], >= 0 (0.012 for smooth concrete, 0.025-0.035 for
        natural channels): a number, ``p -> (M,)``, or a raster (a :class:`Bathymetry`
        whose ``elevation`` holds n).
    """

    def __init__(self, n):
        if is_number(n):
            n = number("Manning.n", n, low=0.0)
        elif isinstance(n, Bathymetry):
            if np.any(n.elevation < 0):
                raise ValueError("`Manning.n` must be >= 0 s/m^(1/3) everywhere; the raster has "
                                 f"{float(np.min(n.elevation)):g}")
        elif not callable(n):
            raise TypeError(f"`Manning.n` must be a number, a callable or a Bathymetry raster, "
                            f"got {type(n).__name__}")
        self.n = n

    def __repr__(self) -> str:
        return f"Manning({self.n!r})"


def sample(raster: tuple, points) -> np.ndarray:
    """The raster ``(origin, spacing, shape, values)`` at ``points`` (M, dim), bilinear and
    flat beyond its edges, computed by the core (the numbers its particles see)."""
    from ._core import sample_raster

    pts = np.ascontiguousarray(points, dtype=np.float64)
    origin, spacing, shape, values = raster
    return sample_raster((list(origin), list(spacing), list(shape),
                          np.ascontiguousarray(values, dtype=np.float64)), pts)


def field_raster(name: str, field, lo: Sequence[float], hi: Sequence[float], dx: float,
                 check: Optional[Callable[[np.ndarray], None]] = None) -> tuple:
    """``field`` (a number, a callable ``(M, dim) -> (M,)`` or a :class:`Bathymetry`) as a raster
    over the box [lo, hi] of particle spacing ``dx``; ``check(values)`` may refuse the values."""
    dim = len(lo)
    if is_number(field):
        value = number(name, field)
        return [0.0] * dim, [1.0] * dim, [1] * dim, np.array([value])
    if isinstance(field, Bathymetry):
        if field.dim != dim:
            raise ValueError(f"`{name}` is a {field.dim}D raster for a {dim}D scene")
        if not field.covers(lo, hi):
            axes = [field.x] if field.y is None else [field.x, field.y]
            span = ", ".join(f"[{a[0]:g}, {a[-1]:g}]" for a in axes)
            box = ", ".join(f"[{l:g}, {h:g}]" for l, h in zip(lo, hi))
            raise ValueError(f"`{name}`'s raster spans {span} m but the computational box "
                             f"(layers included) is {box} m; extend the raster to cover it")
        raster = field.raster()
        if check is not None:
            check(raster[3])
        return raster
    if not callable(field):
        raise TypeError(f"`{name}` must be a number, a callable p -> (M,) or a "
                        f"shallowsph.Bathymetry, got {type(field).__name__}")
    spacing = SAMPLING * dx
    counts = [int(math.ceil((h - l) / spacing)) + 1 for l, h in zip(lo, hi)]
    axes = [l + spacing * np.arange(n) for l, n in zip(lo, counts)]
    grids = np.meshgrid(*axes, indexing="xy")
    nodes = np.stack([g.ravel() for g in grids], axis=1)
    values = _checks.field(name, field, nodes, (len(nodes),))
    if check is not None:
        check(values)
    return [float(a[0]) for a in axes], [spacing] * dim, counts, values
