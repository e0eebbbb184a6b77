"""The run driver: :meth:`Simulation.run <shallowsph.Simulation.run>` with all its keywords.

One loop owns what a run does between the core's steps: snapshots (``every``, ``output``,
``callback``), gauges, the progress bar and checkpoints. Each pass asks the core to advance
to the next time something is due (:func:`drive`), limited to one step when gauges record
every step, to the steps left before the next checkpoint, and to the wall seconds before the
next checkpoint or redraw. The core stops at a step boundary without changing the steps, so
the step sequence is the one of a single ``advance(until)``: how the core lands exactly on an
end time exists only in Rust (rust/core integrator::clamp_to_end).
"""

from __future__ import annotations

import os
import sys
import time
import warnings
from typing import Callable, Optional

from ._checks import integer, number
from ._datasets import Recorder
from .errors import OutputError, SimulationDiverged
from .gauges import Gauges, grid_times, interval
from .progress import RunProgress

__all__ = ["drive", "check_progress"]

#: The end time the core is given for a run of ``steps`` steps without ``until``: far enough
#: that no step is shortened to land on it (it must be finite).
NO_END = sys.float_info.max


class _Due:
    """An ordered series of times; :attr:`next` is the first not reached yet (None: none)."""

    def __init__(self, times):
        self._times = iter(times)
        self.next = next(self._times, None)

    def reached(self, t: float) -> bool:
        """Whether ``t`` reached :attr:`next`; if so, moves on to the time after it."""
        if self.next is None or t < self.next:
            return False
        self.next = next(self._times, None)
        return True


def _snapshot_times(every: Optional[float], t0: float, until: Optional[float]):
    """The grid ``k * every`` after ``t0`` and then ``until`` (if not on the grid)."""
    last = None
    if every is not None:
        for t in grid_times(every, t0, NO_END if until is None else until):
            last = t
            yield t
    if until is not None and (last is None or last < until):
        yield until


def _gauge_list(gauges) -> list:
    if gauges is None:
        return []
    out = [gauges] if isinstance(gauges, Gauges) else list(gauges)
    for g in out:
        if not isinstance(g, Gauges):
            raise TypeError(f"`gauges` must be Gauges or a list of them, got {type(g).__name__}")
    return out


def _path(name: str, value):
    if value is not None and not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"`{name}` must be a file name, got {type(value).__name__}")
    return value


def drive(
    sim,
    core,
    until: Optional[float] = None,
    *,
    steps: Optional[int] = None,
    every: Optional[float] = None,
    output=None,
    callback: Optional[Callable] = None,
    gauges=None,
    progress: Optional[bool] = None,
    checkpoint=None,
    checkpoint_steps: Optional[int] = None,
    checkpoint_seconds: Optional[float] = None,
) -> None:
    """Advances ``sim`` (whose compiled simulation is ``core``) to ``until`` or by ``steps``.

    This is :meth:`Simulation.run <shallowsph.Simulation.run>`; see there for the keywords.
    Snapshots are taken at the start, on the grid ``k * every`` and at the end (without
    ``every``: at the start and the end). The run lands exactly on each snapshot time and,
    for gauges with ``every``, on each sample time; gauges without ``every``, the progress
    bar and checkpoints follow the core's own steps, so they do not change the step sequence.
    """
    if until is None and steps is None:
        raise TypeError("`run` needs an end time `until` or a number of `steps`")
    if until is not None:
        until = number("until", until)
        if until < sim.time:
            raise ValueError(
                f"`until` must be a finite time >= the current time {sim.time} s, got {until}"
            )
    steps = integer("steps", steps, low=0, optional=True)
    every = interval("every", every)
    gauge_list = _gauge_list(gauges)
    if callback is not None and not callable(callback):
        raise TypeError(f"`callback` must be callable, got {type(callback).__name__}")
    _path("output", output)
    _path("checkpoint", checkpoint)
    checkpoint_steps = integer("checkpoint_steps", checkpoint_steps, low=1, optional=True)
    checkpoint_seconds = number("checkpoint_seconds", checkpoint_seconds, low=0.0,
                                low_open=True, optional=True)
    if checkpoint is None and (checkpoint_steps is not None or checkpoint_seconds is not None):
        raise ValueError("`checkpoint_steps` and `checkpoint_seconds` need a `checkpoint` file")
    for g in gauge_list:
        g._bind(sim)
    if steps == 0:
        # No step to take: the run of `until` = now (its output checked and written, its
        # callback and gauges given the current state), not a silent no-op.
        until, steps = sim.time, None
    end = NO_END if until is None else until
    if steps is None:
        check_progress(sim, until)
    # Checks the output's folder (and that netCDF4 is there) before the first step.
    recorder = Recorder(sim, gauge_list, path=output) if output is not None else None
    bar = RunProgress(sim, until, progress, steps=steps)
    snapshots = recorder is not None or callback is not None or every is not None
    if not (snapshots or gauge_list or bar.active or checkpoint is not None):
        core.advance(end, steps=steps)
        return
    t0, first_step = sim.time, sim.steps
    snapshot_due = _Due(_snapshot_times(every, t0, until) if snapshots else ())
    gauge_due = [_Due(grid_times(g.every, t0, end) if g.every is not None else ())
                 for g in gauge_list]
    per_step = any(g.every is None for g in gauge_list)
    saved_step, saved_clock = sim.steps, time.monotonic()
    last_snapshot = None

    def take_snapshot():
        nonlocal last_snapshot
        last_snapshot = sim.time
        if recorder is not None:
            recorder.snapshot(sim)
        if callback is not None:
            callback(sim)

    def finished() -> bool:
        return sim.time >= end or (steps is not None and sim.steps - first_step >= steps)

    try:
        for g in gauge_list:
            g.record(sim)
        if snapshots:
            take_snapshot()
        while not finished():
            target = min([end] + [d.next for d in (snapshot_due, *gauge_due)
                                  if d.next is not None])
            limit = [1] if per_step else []
            if steps is not None:
                limit.append(steps - (sim.steps - first_step))
            if checkpoint_steps is not None:
                limit.append(checkpoint_steps - (sim.steps - saved_step))
            seconds = [bar.interval] if bar.active else []
            if checkpoint_seconds is not None:
                seconds.append(max(checkpoint_seconds - (time.monotonic() - saved_clock), 0.0))
            core.advance(target, seconds=min(seconds, default=None),
                         steps=min(limit, default=None))
            t = sim.time
            for g, due in zip(gauge_list, gauge_due):
                if g.every is None or due.reached(t):
                    g.record(sim)
            if snapshot_due.reached(t):
                take_snapshot()
            bar.update(sim)
            if checkpoint is not None and not finished() and (
                (checkpoint_steps is not None and sim.steps - saved_step >= checkpoint_steps)
                or (checkpoint_seconds is not None
                    and time.monotonic() - saved_clock >= checkpoint_seconds)
            ):
                sim.save(checkpoint)
                saved_step, saved_clock = sim.steps, time.monotonic()
        if snapshots and last_snapshot != sim.time:
            take_snapshot()  # a run of `steps` that ended off the snapshot grid
        if checkpoint is not None:
            sim.save(checkpoint)
    except BaseException as exc:
        # Keep what was recorded: the file shows the run up to the interrupt, divergence or
        # error, and says so in its `status` attribute.
        if recorder is not None:
            _close_after(recorder, exc, sim)
        raise
    finally:
        bar.close()
    if recorder is not None:
        recorder.close("complete")


#: Most time steps a run to ``until`` may need at the current step (a run of 1e10 steps of
#: a thousand particles takes months); beyond it the setup is wrong (``gravity``, ``cfl``,
#: units) more surely than the run is meant. A run with ``steps`` is bounded and not checked.
MAX_STEPS = 1e10


def check_progress(sim, until: float) -> None:
    """Refuses a run to ``until`` that cannot advance, or that would take more than
    :data:`MAX_STEPS` steps of the current ``next_dt``."""
    t, dt = sim.time, sim.next_dt
    if until <= t:
        return
    if not (dt > 0 and t + dt > t):
        raise ValueError(
            f"`until` = {until:g} s cannot be reached: the time step {dt:.3g} s does not "
            f"advance the time {t:g} s in floating point"
        )
    needed = (until - t) / dt
    if needed > MAX_STEPS:
        raise ValueError(
            f"`until` = {until:g} s would take about {needed:.3g} steps of dt = {dt:.3g} s "
            f"(cfl = {sim.options['cfl']:.3g}, gravity = {sim.options['gravity']:.3g}); more "
            f"than {MAX_STEPS:.0g} means the scene or options are off (units?). If it is meant, "
            "bound it with `steps`: run(until=..., steps=N) runs to `until` or N steps"
        )


def _close_after(recorder, exc: BaseException, sim) -> None:
    """Closes the run file after ``exc`` stopped the run; a failure to close is noted on
    ``exc`` (which the caller re-raises) rather than hiding it."""
    if isinstance(exc, KeyboardInterrupt):
        status = f"interrupted at t = {sim.time:g} s"
    elif isinstance(exc, SimulationDiverged):
        status = f"diverged: {exc}"
    else:
        status = f"stopped at t = {sim.time:g} s by {type(exc).__name__}: {exc}"
    try:
        recorder.close(status)
    except OutputError as failed:
        if hasattr(exc, "add_note"):  # Python >= 3.11
            exc.add_note(str(failed))
        else:
            warnings.warn(str(failed), RuntimeWarning, stacklevel=3)
