"""Recorded runs as xarray Datasets and NetCDF files; :mod:`shallowsph.io` is the public face.

:meth:`Simulation.run(until, every=..., output="run.nc") <shallowsph.Simulation.run>` records
the run with a :class:`Recorder` (shallowsph.run drives it), which writes the file through
xarray at the end.

The format of a run file is described in :mod:`shallowsph.io`, which re-exports all of this
and adds :func:`shallowsph.io.scene_file`: reading a run file's scene back needs the scene
files (and through them Simulation), which sit above the run driver that records with this.
"""

from __future__ import annotations

import datetime
import os

import numpy as np

from . import _toml
from ._core import __version__
from .errors import SceneFileError

__all__ = [
    "Recorder",
    "gauges_dataset",
    "paper_pulse_dataset",
    "write_netcdf",
    "scene_attributes",
    "require_xarray",
]

AXES = ("x", "y")
VELOCITY = ("u", "v")

TIME_ATTRS = {"standard_name": "time", "long_name": "simulated time", "units": "s", "axis": "T"}


def require_xarray():
    """The xarray module, or an ImportError that says how to install it."""
    try:
        import xarray
    except ImportError:
        raise ImportError(
            "NetCDF output and Datasets need xarray and netCDF4: "
            "pip install 'shallowsph[io]'"
        ) from None
    return xarray


# -- datasets -----------------------------------------------------------------------------
def scene_attributes(scene, sim=None) -> dict:
    """Global attributes describing ``scene``: its TOML text (or repr), box and domain."""
    try:
        text, fmt = _toml.dumps(scene, simulation=sim), "toml"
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
        xr = require_xarray()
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
    xr = require_xarray()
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
    xr = require_xarray()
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
