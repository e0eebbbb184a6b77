"""Recorded runs: particle snapshots and gauge series as xarray Datasets and NetCDF files.

:meth:`Simulation.run(until, every=..., output="run.nc") <shallowsph.Simulation.run>` records
the snapshots with a :class:`Recorder`, which appends each to the file as it is taken
(NetCDF-3, 64-bit offsets: a failed write keeps the snapshots before it) and closes it with
the gauge series at the end, or when the run stops.

A run file (CF-1.10 conventions, ``featureType = "trajectory"``) has

- dimensions ``time`` (snapshots; seconds of simulated time, ``axis = "T"``, no
  ``standard_name``: they are not dates), ``particle`` (``cf_role = "trajectory_id"``), and
  for gauges ``gauge_time`` and ``gauge`` (the gauge names, ``cf_role = "timeseries_id"``:
  ``ds.gauge_eta.sel(gauge="west")``);
- per snapshot and particle: coordinates ``x`` (``y``) [m] and variables ``u`` (``v``)
  [m s-1], ``depth`` [m], ``eta`` [m] (depth above the still-water depth there),
  ``volume`` [m^(dim+1)], ``smoothing_length`` [m], ``in_layer`` (0/1);
- per snapshot: the totals of :meth:`Simulation.diagnostics
  <shallowsph.Simulation.diagnostics>` over the physical domain (``total_volume``,
  ``wave_energy``, ``volume_exchanged``, ...);
- per gauge sample: ``gauge_eta``, ``gauge_depth``, ``gauge_u`` (``gauge_v``);
- global attributes: ``scene`` (the scene file's TOML text, with the ``[simulation]``
  options, or the scene's repr when it was built from Python functions), ``scene_format``
  (``"toml"`` or ``"repr"``), ``lo``, ``hi``, ``box_lo``, ``box_hi``, ``gravity``, ``dim``,
  ``steps``, ``title`` and ``status``: ``"complete"``, or how the run stopped (``"diverged:
  ..."``, ``"interrupted at t = ... s"``; ``"running"`` if the writer could not close it).

Read one with ``xarray.open_dataset("run.nc")``; :func:`scene_file` rebuilds its scene.
"""

from __future__ import annotations

import os

from . import _datasets
from ._datasets import (Recorder, gauges_dataset, paper_pulse_dataset, require_xarray,
                        scene_attributes, write_netcdf)
from .scenefile import SceneFile, loads

__all__ = [*(name for name in _datasets.__all__ if name != "require_xarray"), "scene_file"]


def scene_file(ds) -> SceneFile:
    """The :class:`~shallowsph.scenefile.SceneFile` stored in a run file's attributes.

    Parameters
    ----------
    ds : xarray.Dataset or str or PathLike
        An opened run file, or its path.

    Raises
    ------
    ValueError
        If the scene was built from Python functions (stored as a repr only).
    """
    if isinstance(ds, (str, os.PathLike)):
        xr = require_xarray()
        with xr.open_dataset(ds) as opened:
            attrs = dict(opened.attrs)
    else:
        attrs = ds.attrs
    if attrs.get("scene_format") != "toml":
        raise ValueError(
            "this file's scene was built from Python functions and is stored only as its repr "
            "(attribute `scene`); it cannot be rebuilt"
        )
    return loads(attrs["scene"])
