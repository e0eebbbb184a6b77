"""Argument checks shared by every constructor: one validator per kind of value.

Each takes the argument's name (written in backticks in the message) and the value, and
returns the value converted (``float``, ``int``, ``bool``) or raises. ``error`` replaces both
TypeError and ValueError by one class (scene files raise :class:`SceneFileError`).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

__all__ = ["is_number", "number", "integer", "boolean", "choice"]


def is_number(value) -> bool:
    """A real number (Python or NumPy), not a bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )


def _bounds(low, high, low_open, high_open) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    return (" " + " and ".join(parts)) if parts else ""


def number(
    name: str,
    value,
    *,
    low: Optional[float] = None,
    high: Optional[float] = None,
    low_open: bool = False,
    high_open: bool = False,
    optional: bool = False,
    error: Optional[type] = None,
) -> Optional[float]:
    """A finite real number within the bounds (``low < value`` with ``low_open``), as float;
    None passes through with ``optional``."""
    if value is None and optional:
        return None
    if not is_number(value):
        what = "a number or None" if optional else "a number"
        raise (error or TypeError)(f"`{name}` must be {what}, got {value!r}")
    try:
        value = float(value)
    except OverflowError:  # an int beyond any float (a scene file's 1000-digit integer)
        raise (error or ValueError)(f"`{name}` must be a finite number, got an integer of "
                                    f"about {int(value.bit_length() * 0.30103)} digits") from None
    ok = math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value < high if high_open else value <= high
    if not ok:
        bounds = _bounds(low, high, low_open, high_open)
        raise (error or ValueError)(f"`{name}` must be a finite number{bounds}, got {value}")
    return value


def integer(name: str, value, *, low: Optional[int] = None, optional: bool = False,
            error: Optional[type] = None) -> Optional[int]:
    """A whole number >= ``low``, as int; None passes through with ``optional``."""
    if value is None and optional:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        what = "an int or None" if optional else "an int"
        raise (error or TypeError)(f"`{name}` must be {what}, got {value!r}")
    if low is not None and value < low:
        raise (error or ValueError)(f"`{name}` must be >= {low}, got {value}")
    return int(value)


def boolean(name: str, value, *, optional: bool = False, error: Optional[type] = None):
    """True or False (a NumPy bool too), as bool; None passes through with ``optional``."""
    if value is None and optional:
        return None
    if not isinstance(value, (bool, np.bool_)):
        what = "True, False or None" if optional else "True or False"
        raise (error or TypeError)(f"`{name}` must be {what}, got {value!r}")
    return bool(value)


def choice(name: str, value, allowed, *, error: Optional[type] = None):
    """One of ``allowed`` (compared with ==), unchanged."""
    try:
        ok = value in allowed
    except (TypeError, ValueError):  # an array, or a value that cannot be compared
        ok = False
    if not ok:
        raise (error or ValueError)(
            f"`{name}` must be one of {', '.join(map(repr, allowed))}, got {value!r}"
        )
    return value


def field(name: str, f, points: np.ndarray, shape: tuple) -> np.ndarray:
    """Evaluates an initial-condition callable (or broadcasts a constant) and checks it.

    A callable must return exactly ``shape`` (an ``eta`` written with ``p[0]`` for
    ``p[:, 0]``, or returning a number, would broadcast to a field it does not mean); a
    constant is a real number (or an array) broadcast to ``shape``. Complex values, strings
    and booleans are refused, not converted."""
    if callable(f):
        try:
            value = f(points.copy())
        except Exception as exc:  # the user's function failed: say which argument it was
            raise ValueError(f"`{name}` raised {type(exc).__name__}: {exc}") from exc
        what = f"the function given as `{name}`"
    else:
        value = f
        what = f"`{name}`"
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{what} must be real numbers, got the string {value!r}")
    try:
        array = np.asarray(value)
    except ValueError as exc:  # ragged nested lists
        raise ValueError(f"{what} must give an array of shape {shape}: {exc}") from None
    if array.dtype.kind == "c":
        raise TypeError(f"{what} gave complex values; the initial state is real: pass the real "
                        "part (np.real) if that is what is meant")
    if array.dtype.kind not in "iuf":
        raise TypeError(f"{what} must give real numbers, got an array of {array.dtype}")
    if callable(f) and array.shape != shape:
        if len(shape) == 2 and array.shape == shape[:1]:
            hint = " (a velocity has one column per axis, also in 1D)"
        elif array.ndim == 0 or array.shape[0] != shape[0]:
            hint = (" (a function of p, shape (N, dim), takes the x coordinate as p[:, 0], "
                    "not p[0])")
        else:
            hint = ""
        raise ValueError(
            f"{what} must return an array of shape {shape} (one value per point), got "
            f"{array.shape}{hint}"
        )
    try:
        value = np.broadcast_to(array.astype(np.float64), shape)
    except ValueError as exc:
        raise ValueError(f"`{name}` must give an array of shape {shape}, got "
                         f"{array.shape}") from exc
    if not np.all(np.isfinite(value)):
        bad = int(np.flatnonzero(~np.isfinite(value.reshape(shape[0], -1)).any(axis=1))[0])
        raise ValueError(f"`{name}` is not finite at the point {points[bad].tolist()}")
    return np.ascontiguousarray(value)
