"""Every exception shallowsph raises of its own, rooted in :class:`ShallowSphError`.

The first three come from the compiled core (``shallowsph._core``), which raises them; the others
are raised in Python. Each stays importable from the module that used to define it
(``shallowsph.checkpoint.CheckpointError``, ``shallowsph.scenefile.SceneFileError``).
"""

from __future__ import annotations

from ._core import LayerEmptied, ShallowSphError, SimulationDiverged

__all__ = ["ShallowSphError", "SimulationDiverged", "LayerEmptied", "CheckpointError",
           "SceneFileError", "OutputError", "SimulationBusy"]


class CheckpointError(ShallowSphError):
    """A checkpoint file is missing, truncated, corrupt, or of an unknown format or version."""


class SceneFileError(ShallowSphError, ValueError):
    """A scene file that is not valid TOML or does not follow the schema.

    The message names the offending key (``[scene] dx``, ``scene.eta[1].center``, ...) and says
    what is allowed there.
    """


class OutputError(ShallowSphError, OSError):
    """A run's output file cannot be written: its folder is missing or not writable (checked
    before the first step), or a write failed during the run (a full disk, a deleted folder).

    The message names the file and says what it holds of the run. An ``OSError`` too, so
    ``except OSError`` still catches it.
    """


class SimulationBusy(ShallowSphError, RuntimeError):
    """A :class:`~shallowsph.Simulation` was used from a second thread while a call from
    another (a ``run``, typically) was in progress. A simulation serves one call at a time;
    the message names both calls. Read it from the run's ``callback`` (same thread), or
    after the run."""
