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
