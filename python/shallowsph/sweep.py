"""Parameter sweeps on any ``concurrent.futures`` executor or a ``dask.distributed`` Client."""

from __future__ import annotations

import dataclasses
import functools
import itertools
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

__all__ = ["sweep", "grid"]


def grid(params: Mapping[str, Sequence]) -> list:
    """The Cartesian product of ``params`` as a list of dicts, the last name varying fastest."""
    names = list(params)
    return [dict(zip(names, combo)) for combo in itertools.product(*(params[n] for n in names))]


def _values(name, values) -> list:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise TypeError(
            f"`params[{name!r}]` must be a list of values to sweep over, got {values!r}"
        )
    values = list(values)
    if not values:
        raise ValueError(f"`params[{name!r}]` is empty")
    if len({_key(v) for v in values}) != len(values):
        raise ValueError(f"`params[{name!r}]` has repeated values: {values}")
    return values


def _key(v):
    try:
        hash(v)
        return v
    except TypeError:
        return repr(v)


def _is_client(executor) -> bool:
    """A dask.distributed Client (duck-typed: submit with a gather)."""
    return hasattr(executor, "submit") and hasattr(executor, "gather") and hasattr(executor, "scheduler_info")


def _scalar(v) -> bool:
    return isinstance(v, (bool, int, float, complex, str, np.number, np.bool_)) or (
        isinstance(v, np.ndarray) and v.ndim == 0
    )


def _as_mapping(result, name: str) -> dict:
    """A task's result as name -> value (scalars or arrays)."""
    if isinstance(result, Mapping):
        return dict(result)
    if dataclasses.is_dataclass(result) and not isinstance(result, type):
        # The scalar fields (e.g. Reflection.amplitude, .energy, ...); arrays whose shape
        # depends on the parameters cannot share a grid: return a dict to keep them.
        return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)
                if _scalar(getattr(result, f.name))}
    return {name: result}


def sweep(
    fn: Callable[..., Any],
    params,
    executor=None,
    *,
    name: Optional[str] = None,
    progress: Optional[bool] = None,
):
    """Runs ``fn(**point)`` for every point of a parameter grid and gathers the results.

    Parameters
    ----------
    fn : callable
        Called with the parameters as keywords. It should build its scene itself from plain
        parameters (or from a TOML scene file) and return a number, a dict of numbers or
        arrays, or a dataclass (whose scalar fields are kept, e.g. a
        :class:`~shallowsph.Reflection`). To run on other processes or machines, ``fn`` must
        be importable there (a module-level function, not a lambda); Scenes and results
        pickle.
    params : dict of str -> sequence, or sequence of dicts
        A dict gives a grid: every combination of the values, and the Dataset has one
        dimension per parameter. A list of dicts gives just those points, along a ``point``
        dimension with the parameters as coordinates.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where to run; default in this process, one after the other. Any object with
        ``submit(fn) -> future`` works; a dask Client (for a cluster:
        ``Client("tcp://scheduler:8786")``) is used through its ``submit`` and ``gather``.
    name : str, optional
        Variable name for results that are plain numbers; default ``fn``'s name.
    progress : bool, optional
        A tqdm bar over the tasks; see :func:`shallowsph.progress.enabled`.

    Returns
    -------
    xarray.Dataset
        The results indexed by the parameters (extra array dimensions are named
        ``<variable>_dim<k>``).

    Raises
    ------
    Exception
        The first task's exception, with the parameters that caused it added as a note.

    Examples
    --------
    >>> import shallowsph as ss
    >>> def square(a, b):
    ...     return a * a + b
    >>> ds = ss.sweep(square, {"a": [1, 2, 3], "b": [0, 10]})
    >>> ds["square"].sel(a=2, b=10).item()
    14
    """
    from ._datasets import require_xarray

    xr = require_xarray()
    if not callable(fn):
        raise TypeError(f"`fn` must be callable, got {type(fn).__name__}")
    name = name or getattr(fn, "__name__", None) or "result"
    if name == "<lambda>":
        name = "result"
    if isinstance(params, Mapping):
        if not params:
            raise ValueError("`params` is empty: give at least one parameter and its values")
        axes = {str(k): _values(k, v) for k, v in params.items()}
        points = grid(axes)
        shape = tuple(len(v) for v in axes.values())
    else:
        points = [dict(p) for p in params]
        if not points or not all(isinstance(p, Mapping) for p in points):
            raise TypeError("`params` must be a dict of name -> values or a list of dicts")
        names = list(points[0])
        for p in points:
            if list(p) != names:
                raise ValueError(f"every point must have the parameters {names}, got {list(p)}")
        axes = None
        shape = (len(points),)

    results = _run_all(fn, points, executor, progress)

    rows = [_as_mapping(r, name) for r in results]
    variables = list(rows[0])
    for p, row in zip(points, rows):
        if list(row) != variables:
            raise ValueError(
                f"fn returned the variables {list(row)} at {p} but {variables} at {points[0]}"
            )
    if axes is not None:
        dims = tuple(axes)
        coords = {k: (k, _coord(v)) for k, v in axes.items()}
    else:
        dims = ("point",)
        coords = {"point": ("point", np.arange(len(points)))}
        for k in points[0]:
            coords[k] = ("point", _coord([p[k] for p in points]))
    data = {}
    for var in variables:
        values = [np.asarray(row[var]) for row in rows]
        shapes = {v.shape for v in values}
        if len(shapes) > 1:
            raise ValueError(
                f"the result `{var}` has different shapes across the sweep ({sorted(shapes)}); "
                "return arrays of one shape, or only scalars"
            )
        tail = values[0].shape
        stacked = np.stack(values).reshape(shape + tail)
        extra = tuple(f"{var}_dim{k}" for k in range(len(tail)))
        data[var] = (dims + extra, stacked)
    fname = getattr(fn, "__qualname__", repr(fn))
    attrs = {"function": f"{getattr(fn, '__module__', '?')}.{fname}", "points": len(points)}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _coord(values):
    arr = np.asarray(values)
    if arr.dtype == object or arr.ndim != 1:
        arr = np.array([repr(v) if not isinstance(v, str) else v for v in values])
    return arr


def _results(points, futures) -> list:
    """The futures' results in order; the first failure cancels the rest and is re-raised
    with its parameters attached."""
    out = []
    for p, f in zip(points, futures):
        try:
            out.append(f.result())
        except Exception as exc:
            for other in futures:
                other.cancel()
            _note(exc, p)
            raise
    return out


def _note(exc: BaseException, point: dict) -> None:
    if hasattr(exc, "add_note"):
        exc.add_note(f"shallowsph.sweep: raised by the point {point}")


def _run_all(fn, points, executor, progress) -> list:
    from .progress import enabled

    bar = None
    if enabled(progress) and len(points) > 1:
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=len(points), desc="sweep", unit="run", leave=False, delay=2.0)
        except ImportError:
            bar = None
    try:
        if executor is None:
            out = []
            for p in points:
                try:
                    out.append(fn(**p))
                except Exception as exc:
                    _note(exc, p)
                    raise
                if bar is not None:
                    bar.update(1)
            return out
        tasks = [functools.partial(fn, **p) for p in points]
        if _is_client(executor):
            futures = [executor.submit(t, pure=False) for t in tasks]
            if bar is not None:
                from distributed import as_completed as dask_completed

                for _ in dask_completed(futures):
                    bar.update(1)
            return _results(points, futures)
        if not hasattr(executor, "submit"):
            raise TypeError(
                "`executor` must be a concurrent.futures.Executor, a dask.distributed Client "
                f"or None, got {type(executor).__name__}"
            )
        futures = [executor.submit(t) for t in tasks]
        if bar is not None:
            import concurrent.futures as cf

            for _ in cf.as_completed(futures):
                bar.update(1)
        return _results(points, futures)
    finally:
        if bar is not None:
            bar.close()
