"""Recorded runs: particle snapshots and gauge series as xarray Datasets and NetCDF files.

:meth:`Simulation.run(until, every=..., output="run.nc") <shallowsph.Simulation.run>` drives
the run through :func:`drive`, which stops on the snapshot and gauge times, calls the
callback, moves the progress bar and, at the end, writes the file through xarray.

A run file (CF-1.10 conventions) has

- dimensions ``time`` (snapshots), ``particle``, and for gauges ``gauge_time``, ``gauge``;
- per snapshot and particle: coordinates ``x`` (``y``) [m] and variables ``u`` (``v``)
  [m s-1], ``depth`` [m], ``eta`` [m] (depth above the still-water depth there),
  ``volume`` [m^(dim+1)], ``smoothing_length`` [m], ``in_layer`` (0/1);
- per snapshot: the totals of :meth:`Simulation.diagnostics
  <shallowsph.Simulation.diagnostics>` over the physical domain (``total_volume``,
  ``wave_energy``, ``volume_exchanged``, ...);
- per gauge sample: ``gauge_eta``, ``gauge_depth``, ``gauge_u`` (``gauge_v``);
- global attributes: ``scene`` (the scene file's TOML text, with the ``[simulation]``
  options, or the scene's repr when it was built from Python functions), ``scene_format``
  (``"toml"`` or ``"repr"``), ``lo``, ``hi``, ``box_lo``, ``box_hi``, ``gravity``, ``dim``.

Read one with ``xarray.open_dataset("run.nc")``; :func:`scene_file` rebuilds its scene.
"""

from __future__ import annotations

import datetime
import math
import os
from typing import Callable, Optional

import numpy as np

from ._core import SimulationDiverged
from .gauges import interval

__all__ = [
    "drive",
    "Recorder",
    "gauges_dataset",
    "paper_pulse_dataset",
    "write_netcdf",
    "scene_attributes",
    "scene_file",
]

AXES = ("x", "y")
VELOCITY = ("u", "v")

TIME_ATTRS = {"standard_name": "time", "long_name": "simulated time", "units": "s", "axis": "T"}


def _xarray():
    try:
        import xarray
    except ImportError:
        raise ImportError(
            "NetCDF output and Datasets need xarray and netCDF4: "
            "pip install 'shallowsph[io]'"
        ) from None
    return xarray


# -- the run driver -----------------------------------------------------------------------
def _clamp_to_end(dt: float, remaining: float) -> float:
    """The core's rule for the step before an end time (rust/core integrator::clamp_to_end)."""
    if dt >= remaining:
        return remaining
    if dt > 0.5 * remaining:
        return 0.5 * remaining
    return dt


def _one_step_target(sim, end: float) -> float:
    """A time to advance to so the core takes exactly its next step (landing on ``end`` if
    that step reaches it), reproducing the step sequence of one ``advance(end)`` call."""
    t = sim.time
    remaining = end - t
    d = _clamp_to_end(sim._sim.next_dt, remaining)
    if d >= remaining:
        return end
    target = t + d
    # Rounding may leave target - t a hair above d, which the core would split in two.
    while target - t > d:
        target = float(np.nextafter(target, -math.inf))
    if target <= t:
        target = float(np.nextafter(t, math.inf))
    return target


def _gauge_list(gauges) -> list:
    from .gauges import Gauges

    if gauges is None:
        return []
    if isinstance(gauges, Gauges):
        return [gauges]
    out = list(gauges)
    for g in out:
        if not isinstance(g, Gauges):
            raise TypeError(f"`gauges` must be Gauges or a list of them, got {type(g).__name__}")
    return out


def drive(
    sim,
    until: float,
    *,
    every: Optional[float] = None,
    output=None,
    callback: Optional[Callable] = None,
    gauges=None,
    progress: Optional[bool] = None,
) -> None:
    """Advances ``sim`` to ``until`` with snapshots, gauges, a callback and a progress bar.

    This is :meth:`Simulation.run <shallowsph.Simulation.run>` with its keywords; see there.
    Snapshots are taken at the start, on the grid ``k * every`` and at ``until`` (without
    ``every``: at the start and the end). The run lands exactly on each snapshot time and,
    for gauges with ``every``, on each sample time; gauges without ``every`` and the progress
    bar follow the core's own steps, so they do not change the step sequence.
    """
    from .gauges import _grid
    from .progress import RunProgress

    gauge_list = _gauge_list(gauges)
    every = interval("every", every)
    if callback is not None and not callable(callback):
        raise TypeError(f"`callback` must be callable, got {type(callback).__name__}")
    if output is not None and not isinstance(output, (str, os.PathLike)):
        raise TypeError(f"`output` must be a file name, got {type(output).__name__}")
    if output is not None:
        _xarray()  # fail before running, not after
    for g in gauge_list:
        g._bind(sim)
    bar = RunProgress(sim, until, progress)
    plain = every is None and output is None and callback is None and not gauge_list
    if plain and not bar.active:
        sim._sim.advance(until)
        return
    recorder = Recorder(sim, gauge_list) if output is not None else None
    snapshots = recorder is not None or callback is not None or every is not None
    t0 = sim.time
    snap_times = list(_grid(every, t0, until)) if every is not None else []
    if snapshots and (not snap_times or snap_times[-1] < until):
        snap_times.append(until)
    gauge_due = [list(g.due(t0, until)) for g in gauge_list]
    per_step = bar.active or any(g.every is None for g in gauge_list)

    def at_snapshot():
        if recorder is not None:
            recorder.snapshot(sim)
        if callback is not None:
            callback(sim)

    finished = False
    try:
        for g in gauge_list:
            g.record(sim)
        if snapshots:
            at_snapshot()
        si = 0
        gi = [0] * len(gauge_list)
        while sim.time < until:
            end = until
            if si < len(snap_times):
                end = min(end, snap_times[si])
            for k, due in enumerate(gauge_due):
                if gi[k] < len(due):
                    end = min(end, due[gi[k]])
            target = _one_step_target(sim, end) if per_step else end
            sim._sim.advance(target)
            t = sim.time
            for k, g in enumerate(gauge_list):
                if g.every is None:
                    g.record(sim)
                elif gi[k] < len(gauge_due[k]) and t >= gauge_due[k][gi[k]]:
                    g.record(sim)
                    gi[k] += 1
            if si < len(snap_times) and t >= snap_times[si]:
                si += 1
                at_snapshot()
            bar.update(sim)
        finished = True
    except (KeyboardInterrupt, SimulationDiverged):
        # Keep what was recorded: the file shows the run up to the interrupt or divergence.
        if recorder is not None and recorder.times:
            recorder.write(output)
        raise
    finally:
        bar.close()
    if finished and recorder is not None:
        recorder.write(output)


# -- datasets -----------------------------------------------------------------------------
def scene_attributes(scene, sim=None) -> dict:
    """Global attributes describing ``scene``: its TOML text (or repr), box and domain."""
    from .scenefile import SceneFileError, dumps

    try:
        text, fmt = dumps(scene, simulation=sim), "toml"
    except SceneFileError:
        text, fmt = repr(scene), "repr"
        if sim is not None:
            text += f"\noptions: {sim.options}"
    return {
        "scene": text,
        "scene_format": fmt,
        "dim": np.int32(scene.dim),
        "lo": np.array(scene.lo, dtype=np.float64),
        "hi": np.array(scene.hi, dtype=np.float64),
        "box_lo": np.array(scene.box_lo, dtype=np.float64),
        "box_hi": np.array(scene.box_hi, dtype=np.float64),
        "gravity": np.float64(scene.gravity),
        "layers": ", ".join(f"{side}: {layer!r}" for side, layer in scene.layers.items()) or "none",
    }


def _global_attrs(title: str) -> dict:
    from . import __version__

    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat()
    return {
        "Conventions": "CF-1.10",
        "title": title,
        "source": f"shallowsph {__version__} (shallow-water SPH)",
        "history": f"{now} written by shallowsph {__version__}",
        "references": (
            "D. Molteni, R. Grammauta, E. Vitanza, Simple absorbing layer conditions for "
            "shallow wave simulations with Smoothed Particle Hydrodynamics, Ocean Engineering "
            "62 (2013)"
        ),
    }


def _units_power(dim_extra: int) -> str:
    return "m" if dim_extra == 1 else f"m{dim_extra}"


class Recorder:
    """Collects particle snapshots (and gauges) of a run; builds the Dataset, writes NetCDF.

    Parameters
    ----------
    sim : Simulation
        The run.
    gauges : list of Gauges, optional
        Gauge series to add to the Dataset.
    """

    def __init__(self, sim, gauges=()):
        self.sim = sim
        self.gauges = list(gauges)
        self.times: list = []
        self._frames: list = []
        self._diag: list = []

    def snapshot(self, sim=None) -> None:
        """Records the particles and totals now (a repeated time is skipped)."""
        sim = self.sim if sim is None else sim
        t = sim.time
        if self.times and t <= self.times[-1]:
            return
        p = sim.particles()
        p.pop("alpha", None)  # not written
        d = sim.diagnostics()
        still = sim.scene.still_depth(np.asarray(p["position"], dtype=np.float64))
        p["eta"] = (p["depth"] - still).astype(p["depth"].dtype)
        self.times.append(t)
        self._frames.append(p)
        self._diag.append(d)

    def to_dataset(self):
        """The snapshots and gauge series as an :class:`xarray.Dataset`."""
        xr = _xarray()
        sim = self.sim
        dim = sim.dim
        n = len(sim)
        stack = {k: np.stack([f[k] for f in self._frames]) if self._frames else None
                 for k in ("position", "velocity", "depth", "eta", "volume", "smoothing_length", "in_layer")}
        t = np.array(self.times, dtype=np.float64)
        shape0 = (0, n)
        dtype = np.float32 if sim.precision == "float32" else np.float64

        def get(k, shape_tail=()):
            v = stack[k]
            return np.zeros(shape0 + shape_tail, dtype=dtype) if v is None else v

        dims = ("time", "particle")
        coords = {
            "time": ("time", t, TIME_ATTRS),
            "particle": ("particle", np.arange(n, dtype=np.int32),
                         {"long_name": "particle index, in the lattice order of Scene.lattice()"}),
        }
        position = get("position", (dim,))
        velocity = get("velocity", (dim,))
        for a in range(dim):
            coords[AXES[a]] = (dims, position[:, :, a], {
                "long_name": f"particle {AXES[a]} position", "units": "m", "axis": AXES[a].upper(),
            })
        data = {}
        for a in range(dim):
            data[VELOCITY[a]] = (dims, velocity[:, :, a], {
                "standard_name": f"barotropic_sea_water_{AXES[a]}_velocity",
                "long_name": f"depth-averaged {AXES[a]} velocity", "units": "m s-1",
            })
        data["depth"] = (dims, get("depth"), {
            "standard_name": "sea_floor_depth_below_sea_surface",
            "long_name": "water depth", "units": "m",
        })
        data["eta"] = (dims, get("eta"), {
            "standard_name": "sea_surface_height_above_mean_sea_level",
            "long_name": "surface elevation above the still water", "units": "m",
        })
        data["volume"] = (dims, get("volume"), {
            "long_name": "water volume carried by the particle (per unit width in 1D)",
            "units": _units_power(dim + 1),
        })
        data["smoothing_length"] = (dims, get("smoothing_length"), {
            "long_name": "SPH smoothing length h", "units": "m",
        })
        in_layer = stack["in_layer"]
        in_layer = np.zeros(shape0, dtype=np.int8) if in_layer is None else in_layer.astype(np.int8)
        data["in_layer"] = (dims, in_layer, {
            "long_name": "particle is in an absorbing layer",
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "physical_domain absorbing_layer",
        })
        diag_units = {
            "volume": ("total_volume", "water volume in the physical domain", dim + 1),
            "energy": ("energy", "kinetic plus potential energy per unit density", dim + 3),
            "kinetic": ("kinetic_energy", "kinetic energy per unit density", dim + 3),
            "potential": ("potential_energy", "potential energy per unit density", dim + 3),
            "wave_energy": ("wave_energy", "energy of the disturbance per unit density", dim + 3),
            "volume_exchanged": ("volume_exchanged",
                                 "net volume that entered the domain from the layers", dim + 1),
            "volume_layers": ("volume_layers", "water volume in the absorbing layers", dim + 1),
            "volume_sink": ("volume_sink", "net volume the layers' sinks added", dim + 1),
        }
        for key, (name, long_name, power) in diag_units.items():
            values = np.array([d[key] for d in self._diag], dtype=np.float64)
            units = _units_power(power) + (" s-2" if "energy" in name else "")
            data[name] = ("time", values, {"long_name": long_name + " (physical domain)"
                                           if key in ("volume", "energy", "kinetic", "potential", "wave_energy")
                                           else long_name, "units": units})
        momentum = np.array([d["momentum"] for d in self._diag], dtype=np.float64).reshape(len(t), dim)
        for a in range(dim):
            data[f"momentum_{AXES[a]}"] = ("time", momentum[:, a], {
                "long_name": f"{AXES[a]} momentum in the physical domain per unit density",
                "units": _units_power(dim + 2) + " s-1",
            })
        attrs = _global_attrs("shallowsph run")
        attrs.update(scene_attributes(sim.scene, sim))
        attrs["steps"] = np.int64(sim.steps)
        ds = xr.Dataset(data, coords=coords, attrs=attrs)
        for k, g in enumerate(self.gauges):
            ds = ds.merge(gauges_dataset(g, suffix="" if k == 0 else f"_{k}"),
                          combine_attrs="drop_conflicts")
        return ds

    def write(self, path) -> None:
        """Writes the Dataset to the NetCDF file ``path`` (replacing it)."""
        write_netcdf(self.to_dataset(), path)


def gauges_dataset(gauges, suffix: str = ""):
    """The series of ``gauges`` as an :class:`xarray.Dataset` (``gauge_*`` variables)."""
    xr = _xarray()
    m, dim = gauges.points.shape
    gt, gg = f"gauge_time{suffix}", f"gauge{suffix}"
    coords = {
        gt: (gt, gauges.t, dict(TIME_ATTRS, long_name="gauge sample time")),
        gg: (gg, np.arange(m, dtype=np.int32), {"long_name": "gauge index"}),
        f"gauge_name{suffix}": (gg, np.array(gauges.names, dtype=str), {"long_name": "gauge name"}),
    }
    for a in range(dim):
        coords[f"gauge_{AXES[a]}{suffix}"] = (gg, gauges.points[:, a], {
            "long_name": f"gauge {AXES[a]} position", "units": "m",
        })
    dims = (gt, gg)
    data = {
        f"gauge_eta{suffix}": (dims, gauges.eta, {
            "standard_name": "sea_surface_height_above_mean_sea_level",
            "long_name": "surface elevation above the still water at the gauge", "units": "m",
        }),
        f"gauge_depth{suffix}": (dims, gauges.depth, {
            "standard_name": "sea_floor_depth_below_sea_surface",
            "long_name": "water depth at the gauge", "units": "m",
        }),
    }
    u = gauges.u
    for a in range(dim):
        data[f"gauge_{VELOCITY[a]}{suffix}"] = (dims, u[:, :, a], {
            "standard_name": f"barotropic_sea_water_{AXES[a]}_velocity",
            "long_name": f"depth-averaged {AXES[a]} velocity at the gauge", "units": "m s-1",
        })
    still = gauges.still_depth
    if still is not None:
        data[f"gauge_still_depth{suffix}"] = (gg, still, {
            "standard_name": "sea_floor_depth_below_mean_sea_level",
            "long_name": "still-water depth at the gauge", "units": "m",
        })
    attrs = {"gauge_every": "every step" if gauges.every is None else f"{gauges.every:g} s"}
    if not suffix:
        attrs = dict(_global_attrs("shallowsph gauges"), **attrs)
        if gauges._sim is not None:
            attrs.update(scene_attributes(gauges._sim.scene, gauges._sim))
    return xr.Dataset(data, coords=coords, attrs=attrs)


def paper_pulse_dataset(result):
    """The profiles of :func:`shallowsph.experiments.paper_pulse_1d` as a Dataset.

    Dimensions ``run`` (wall, layer, infinity), ``time`` and ``x``; variable ``eta``; the
    summary numbers as variables and attributes.
    """
    xr = _xarray()
    runs = list(result.eta)
    eta = np.stack([result.eta[r] for r in runs])
    data = {
        "eta": (("run", "time", "x"), eta, {
            "standard_name": "sea_surface_height_above_mean_sea_level",
            "long_name": "surface elevation above the still water", "units": "m",
        }),
        "steps": ("run", np.array([result.steps[r] for r in runs], dtype=np.int64),
                  {"long_name": "time steps taken"}),
        "wall_time": ("run", np.array([result.wall_time[r] for r in runs], dtype=np.float64),
                      {"long_name": "wall-clock time of the run", "units": "s"}),
        "particles": ("run", np.array([result.particles[r] for r in runs], dtype=np.int64),
                      {"long_name": "number of particles, layers included"}),
    }
    coords = {
        "run": ("run", np.array(runs, dtype=str),
                {"long_name": "closure of the domain: walls, absorbing layers, or a domain so "
                              "large nothing returns (infinity)"}),
        "time": ("time", np.asarray(result.t, dtype=np.float64), TIME_ATTRS),
        "x": ("x", np.asarray(result.x, dtype=np.float64),
              {"long_name": "x position", "units": "m", "axis": "X"}),
    }
    attrs = _global_attrs("shallowsph default scene: the paper's 1D pulse at 3/4 X")
    attrs.update(scene_attributes(result.scene))
    attrs.update(
        reflection=np.float64(result.reflection),
        reflection_comment="max |eta_layer - eta_infinity| over the late frames / the incident "
                           "half amplitude",
        energy_left=np.float64(result.energy_left),
        volume_budget_error=np.float64(result.volume_budget_error),
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _engine():
    for module, engine in (("netCDF4", "netcdf4"), ("h5netcdf", "h5netcdf"), ("scipy", "scipy")):
        try:
            __import__(module)
            if module == "h5netcdf":
                __import__("h5py")
        except ImportError:
            continue
        return engine
    raise ImportError(
        "writing NetCDF needs a NetCDF library for xarray: pip install 'shallowsph[io]' "
        "(netCDF4)"
    )


def write_netcdf(ds, path) -> None:
    """Writes ``ds`` to ``path`` (NetCDF4, compressed, with netCDF4 or h5netcdf; NetCDF3
    with scipy), replacing the file."""
    engine = _engine()
    encoding = {}
    if engine in ("netcdf4", "h5netcdf"):
        for name, var in ds.variables.items():
            if var.ndim >= 2 and var.dtype.kind == "f":
                encoding[name] = {"zlib": True, "complevel": 4}
    path = os.fspath(path)
    tmp = path + ".part"
    ds.to_netcdf(tmp, engine=engine, encoding=encoding)
    os.replace(tmp, path)


def scene_file(ds):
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
    from .scenefile import loads

    if isinstance(ds, (str, os.PathLike)):
        xr = _xarray()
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
