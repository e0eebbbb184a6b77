"""Progress bars (tqdm) for long runs: on in a terminal, off in CI, in logs and on request."""

from __future__ import annotations

import math
import os
import sys
import time
from typing import Optional

from ._checks import boolean

__all__ = ["enabled", "RunProgress", "DELAY"]

#: Seconds of wall time before a bar appears: short runs never show one.
DELAY = 2.0
#: Seconds between redraws.
MININTERVAL = 0.25
#: With ``progress=None``, runs estimated below this many particle-steps (a couple of
#: seconds) get no bar and run in one call to the core, as without a terminal.
AUTO_MIN_WORK = 1e7


def enabled(progress: Optional[bool] = None, stream=None) -> bool:
    """Whether to show a progress bar.

    ``progress=True`` or ``False`` decides; ``None`` (the default) shows one only when the
    stream (standard error) is a terminal and the environment variable ``CI`` is not set, so
    logs and CI output never get one. ``SHALLOWSPH_PROGRESS=0`` or ``1`` overrides ``None``.
    """
    if progress is not None:
        return boolean("progress", progress)
    env = os.environ.get("SHALLOWSPH_PROGRESS", "").strip().lower()
    if env in ("0", "false", "no", "off"):
        return False
    if env in ("1", "true", "yes", "on"):
        return True
    if os.environ.get("CI", "").strip().lower() not in ("", "0", "false"):
        return False
    stream = sys.stderr if stream is None else stream
    try:
        return stream is not None and stream.isatty()
    except (AttributeError, ValueError):
        return False


class RunProgress:
    """A tqdm bar over simulated time, with steps per second; a no-op when disabled.

    Parameters
    ----------
    sim : Simulation
        The run to follow.
    until : float or None
        End time [s]; None for a run of ``steps`` steps, which the bar then counts.
    progress : bool or None
        See :func:`enabled`.
    delay : float, optional
        Wall seconds before the bar appears; default :data:`DELAY`.
    steps : int, optional
        The run's step limit.
    """

    #: Wall seconds between the bar's updates (the driver stops the core that often).
    interval = MININTERVAL

    def __init__(self, sim, until: Optional[float], progress: Optional[bool] = None,
                 delay: Optional[float] = None, desc: str = "shallowsph",
                 steps: Optional[int] = None):
        self.active = enabled(progress)
        self._bar = None
        if self.active and progress is None:
            work = math.inf if until is None else (until - sim.time) / max(sim.next_dt, 1e-300)
            if steps is not None:
                work = min(work, steps)
            self.active = len(sim) * work >= AUTO_MIN_WORK
        if not self.active:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            if progress:
                raise ImportError(
                    "progress=True needs tqdm: pip install tqdm (or 'shallowsph[io]')"
                ) from None
            self.active = False
            return
        self._t0 = sim.time
        self._steps0 = sim.steps
        self._start = time.perf_counter()
        self._shown = 0.0
        self._by_steps = until is None
        total = steps if self._by_steps else max(until - self._t0, 0.0)
        self._bar = tqdm(
            total=total,
            desc=desc,
            unit="step" if self._by_steps else "s",
            delay=DELAY if delay is None else delay,
            leave=False,
            mininterval=MININTERVAL,
            file=sys.stderr,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}{postfix}]",
            dynamic_ncols=True,
        )
        self._end = f"step {self._steps0 + steps}" if self._by_steps else f"{until:.4g} s"
        self._last_postfix = -float("inf")

    def update(self, sim) -> None:
        """Moves the bar to ``sim.time``."""
        if self._bar is None:
            return
        done = sim.steps - self._steps0 if self._by_steps else sim.time - self._t0
        now = time.perf_counter()
        if now - self._last_postfix >= MININTERVAL:
            rate = (sim.steps - self._steps0) / max(now - self._start, 1e-9)
            # Set without refreshing: update() below redraws at tqdm's own pace.
            self._bar.postfix = f"t = {sim.time:.4g} s (to {self._end}), {rate:,.0f} steps/s"
            self._last_postfix = now
        self._bar.update(done - self._shown)
        self._shown = done

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
