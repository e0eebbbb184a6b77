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
import pathlib

import numpy as np

from . import _toml
from ._core import __version__
from .errors import OutputError, SceneFileError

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

#: Simulated time: seconds from the scene's initial state, not a date, so the variables carry
#: no ``standard_name: time`` (CF reserves it for "seconds since <date>").
TIME_ATTRS = {"long_name": "simulated time since the initial state", "units": "s", "axis": "T"}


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


def require_netcdf4():
    """The netCDF4 module (run files are written with it as the run goes), or an ImportError
    that says how to install it."""
    require_xarray()
    try:
        import netCDF4
    except ImportError:
        raise ImportError(
            "writing run files as the run goes needs netCDF4: pip install 'shallowsph[io]'"
        ) from None
    return netCDF4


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
        # eta is measured from the still level over a bed; its elevation [m].
        **({"level": np.float64(scene.level)} if scene.bed is not None else {}),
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


#: The diagnostics written per snapshot: key -> (variable, long name, power of m in the unit).
DIAGNOSTICS = {
    "volume": ("total_volume", "water volume in the physical domain", 1),
    "energy": ("energy", "kinetic plus potential energy per unit density (physical domain)", 3),
    "kinetic": ("kinetic_energy", "kinetic energy per unit density (physical domain)", 3),
    "potential": ("potential_energy", "potential energy per unit density (physical domain)", 3),
    "wave_energy": ("wave_energy", "energy of the disturbance per unit density (physical "
                    "domain)", 3),
    "volume_exchanged": ("volume_exchanged",
                         "net volume that entered the domain from the layers", 1),
    "volume_layers": ("volume_layers", "water volume in the absorbing layers", 1),
    "volume_sink": ("volume_sink", "net volume the layers' sinks added", 1),
}


def _snapshot_fields(sim) -> dict:
    """The variables of one snapshot of ``sim``: name -> (dims, values, attrs), the dims
    without the leading ``time``. The one description of a run file's per-snapshot content:
    :meth:`Recorder.to_dataset` stacks it, the NetCDF stream appends it."""
    dim = sim.dim
    p = sim.particles()
    d = sim.diagnostics()
    if "bed" in p:  # over a bed: the surface's height above the still level
        eta = (p["depth"] + p["bed"] - sim.scene.level).astype(p["depth"].dtype)
    else:
        still = sim.scene.still_depth(np.asarray(p["position"], dtype=np.float64))
        eta = (p["depth"] - still).astype(p["depth"].dtype)
    per = ("particle",)
    ids = p.pop("id")
    out = {}
    for a in range(dim):
        out[AXES[a]] = (per, p["position"][:, a], {
            "long_name": f"particle {AXES[a]} position", "units": "m", "axis": AXES[a].upper(),
        })
    for a in range(dim):
        out[VELOCITY[a]] = (per, p["velocity"][:, a], {
            "standard_name": f"barotropic_sea_water_{AXES[a]}_velocity",
            "long_name": f"depth-averaged {AXES[a]} velocity", "units": "m s-1",
        })
    out["depth"] = (per, p["depth"], {
        "standard_name": "sea_floor_depth_below_sea_surface",
        "long_name": "water depth", "units": "m",
    })
    out["eta"] = (per, eta, {
        "standard_name": "sea_surface_height_above_mean_sea_level",
        "long_name": "surface elevation above the still water", "units": "m",
    })
    if "bed" in p:
        out["bed"] = (per, p["bed"], {
            "standard_name": "bedrock_altitude",
            "long_name": "bed elevation under the particle (up positive)", "units": "m",
        })
    out["volume"] = (per, p["volume"], {
        "long_name": "water volume carried by the particle (per unit width in 1D)",
        "units": _units_power(dim + 1),
    })
    out["smoothing_length"] = (per, p["smoothing_length"], {
        "long_name": "SPH smoothing length h", "units": "m",
    })
    flags = {"flag_values": np.array([0, 1], dtype=np.int8),
             "flag_meanings": "physical_domain absorbing_layer"}
    in_layer = p["in_layer"].astype(np.int8)
    if _splits(sim):
        flags = {"flag_values": np.array([-1, 0, 1], dtype=np.int8),
                 "flag_meanings": "not_yet_made physical_domain absorbing_layer"}
    out["in_layer"] = (per, in_layer, {"long_name": "particle is in an absorbing layer",
                                       **flags})
    if _splits(sim):
        out["particle_id"] = (per, ids.astype(np.int64), {
            "long_name": "particle identity over the run (rows move as particles are split "
                         "and merged; -1 for an unused row)",
        })
    for key, (name, long_name, power) in DIAGNOSTICS.items():
        units = _units_power(dim + power) + (" s-2" if "energy" in name else "")
        out[name] = ((), np.float64(d[key]), {"long_name": long_name, "units": units})
    momentum = np.asarray(d["momentum"], dtype=np.float64)
    for a in range(dim):
        out[f"momentum_{AXES[a]}"] = ((), momentum[a], {
            "long_name": f"{AXES[a]} momentum in the physical domain per unit density",
            "units": _units_power(dim + 2) + " s-1",
        })
    return out


def _splits(sim) -> bool:
    """Whether ``sim`` splits and merges particles (``split_spacing``, or in its layers
    ``layer_split_spacing``), so that its count and its rows may change."""
    return splits(sim.user_options)


def splits(options) -> bool:
    """Whether the resolved ``options`` split and merge particles, so that the count and the
    rows may change (the layers' ``layer_split_spacing`` is None without layers)."""
    return (options.get("split_spacing") is not None
            or options.get("layer_split_spacing") is not None)


#: What a run file holds in a row no particle uses (splitting and merging change the count):
#: NaN, and -1 for the integer columns (``in_layer``, ``particle_id``).
UNUSED_INT = -1


def _rows(fields) -> int:
    """The particle count of one snapshot's fields."""
    return len(fields["depth"][1])


def _padded_fields(fields, width: int) -> dict:
    """One snapshot's fields (:func:`_snapshot_fields`) with ``width`` particle rows, the
    unused ones NaN (floats) or -1 (integers)."""
    n = _rows(fields)
    if width == n:
        return fields
    out = {}
    for name, (dims, value, attrs) in fields.items():
        if dims[:1] == ("particle",):
            value = np.asarray(value)
            pad = [(0, width - n)] + [(0, 0)] * (value.ndim - 1)
            fill = np.nan if value.dtype.kind == "f" else UNUSED_INT
            value = np.pad(value, pad, constant_values=fill)
        out[name] = (dims, value, attrs)
    return out


def _run_dataset(sim, times, frames, gauges=(), status: str = "complete"):
    """The run file's Dataset of the snapshot ``frames`` (lists of :func:`_snapshot_fields`)
    taken at ``times``, and the series of ``gauges``."""
    xr = require_xarray()
    # Where splitting and merging change the count, every snapshot has the most rows any
    # has, the unused ones NaN (in_layer and particle_id -1).
    n = max(map(_rows, frames)) if frames else len(sim)
    frames = [_padded_fields(f, n) for f in frames]
    template = frames[0] if frames else _snapshot_fields(sim)
    coords = {
        "time": ("time", np.array(times, dtype=np.float64), TIME_ATTRS),
        "particle": ("particle", np.arange(n, dtype=np.int32), {
            "long_name": "particle index, in the lattice order of Scene.lattice()",
            "cf_role": "trajectory_id",
        }),
    }
    data = {}
    for name, (dims, value, attrs) in template.items():
        if frames:
            stacked = np.stack([f[name][1] for f in frames])
        else:
            stacked = np.zeros((0,) + np.shape(value), dtype=np.asarray(value).dtype)
        (coords if name in AXES else data)[name] = (("time",) + dims, stacked, attrs)
    count = f"up to {n}" if _splits(sim) else f"{n}"
    attrs = _global_attrs(f"shallowsph run: {sim.dim}D scene of {count} particles")
    attrs["featureType"] = "trajectory"
    attrs.update(scene_attributes(sim.scene, sim))
    attrs["steps"] = _steps_attribute(sim.steps)
    attrs["status"] = status
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    if gauges:
        ds = ds.merge(_gauge_series(gauges))
    return ds


def _gauge_series(gauges):
    """The ``gauge_*`` variables of a run file's gauges (suffixed ``_1``, ``_2``, ... after the
    first), without global attributes."""
    xr = require_xarray()
    parts = [gauges_dataset(g, suffix="" if k == 0 else f"_{k}") for k, g in enumerate(gauges)]
    ds = xr.merge(parts, combine_attrs="override")
    ds.attrs = {f"gauge_every{'' if k == 0 else f'_{k}'}": part.attrs["gauge_every"]
                for k, part in enumerate(parts)}
    return ds


class Recorder:
    """Collects particle snapshots (and gauges) of a run: in memory for a Dataset, or appended
    to a NetCDF file as the run goes.

    Parameters
    ----------
    sim : Simulation
        The run.
    gauges : list of Gauges, optional
        Gauge series to add to the Dataset (or the file, when it is closed).
    path : str or PathLike, optional
        Write each snapshot to this NetCDF file as it is taken (memory stays bounded) instead
        of keeping it; the folder is checked here, before the run, and the file is written as
        ``path + ".part"`` and renamed to ``path`` by :meth:`close`.
    """

    def __init__(self, sim, gauges=(), path=None):
        self.sim = sim
        self.gauges = list(gauges)
        self.times: list = []
        self._frames: list = []
        self._stream = None if path is None else _Stream(path)

    @property
    def path(self):
        """The file written (None when recording in memory)."""
        return None if self._stream is None else self._stream.path

    def snapshot(self, sim=None) -> None:
        """Records the particles and totals now (a repeated time is skipped)."""
        sim = self.sim if sim is None else sim
        t = sim.time
        if self.times and t <= self.times[-1]:
            return
        fields = _snapshot_fields(sim)
        if self._stream is not None:
            self._stream.append(self, t, fields)
        else:
            self._frames.append(fields)
        self.times.append(t)

    def to_dataset(self):
        """The snapshots and gauge series as an :class:`xarray.Dataset` (a recorder that
        writes a file holds none: open the file)."""
        if self._stream is not None:
            raise ValueError(f"this Recorder writes its snapshots to {self.path}; open that "
                             "file with xarray.open_dataset")
        return _run_dataset(self.sim, self.times, self._frames, self.gauges)

    def write(self, path) -> None:
        """Writes the Dataset to the NetCDF file ``path`` (replacing it)."""
        write_netcdf(self.to_dataset(), path)

    def close(self, status: str = "complete") -> None:
        """Finishes the file of a recorder with a ``path``: the gauge series, the step count
        and ``status`` (``"complete"``, or how the run stopped) as attributes, then the rename
        from ``.part``. Nothing to do in memory, before the first snapshot or a second time."""
        if self._stream is not None:
            self._stream.close(self, status)


def check_output(path, name: str = "output") -> pathlib.Path:
    """``path`` as a Path, or an OutputError (naming the argument ``name``) if its folder is
    missing or not writable, or it is a folder."""
    path = pathlib.Path(os.fspath(path))
    folder = path.parent
    if not folder.is_dir():
        raise OutputError(
            f"`{name}`: the folder {str(folder)!r} of {str(path)!r} does not exist; create it "
            "or write elsewhere"
        )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"`{name}`: the folder {str(folder)!r} is not writable")
    if path.is_dir():
        raise OutputError(f"`{name}`: {str(path)!r} is a folder; give a file name")
    return path


#: The format of run files written as the run goes. NetCDF-3 (64-bit offsets) appends each
#: snapshot as a record, and a write that fails (a full disk) leaves the records synced
#: before it readable; a NetCDF-4 (HDF5) file whose write fails is unreadable as a whole
#: (measured under a file-size limit, at five sizes: every NetCDF-4 file lost, every
#: NetCDF-3 file kept). The price is no compression.
STREAM_FORMAT = "NETCDF3_64BIT"


class _Stream:
    """A run file written as the run goes: the first snapshot through xarray (the layout, the
    attributes, an unlimited ``time``), each later one appended with netCDF4 and synced to
    disk, the gauges added when it is closed."""

    def __init__(self, path):
        self.path = check_output(path)
        self.part = self.path.with_name(self.path.name + ".part")
        self._nc = None
        self._closed = False
        require_netcdf4()

    def _failed(self, recorder, action: str, exc: BaseException) -> OutputError:
        """Closes the file after a failed write and keeps what it holds; the error says what.

        Each snapshot was synced to disk once written, so the file holds the snapshots before
        the failure even when the library cannot close it cleanly (its state after a write
        error is not to be trusted in this process: the file is not reopened to check)."""
        self._closed = True
        clean = True
        try:
            if self._nc is not None:
                self._nc.close()
        except Exception:
            clean = False
        self._nc = None
        kept = len(recorder.times)
        if kept == 0:
            if self.part.exists():
                self.part.unlink()
            what = "no step was taken"
        elif not self.part.exists():
            what = "nothing was kept: the file was removed during the run"
        else:
            if clean:
                _set_status(self.part, f"write failed {action}: the first {kept} snapshot(s) "
                            "are complete")
            os.replace(self.part, self.path)
            what = (f"{str(self.path)!r} keeps the {kept} snapshot(s) to t = "
                    f"{recorder.times[-1]:g} s written before it (a snapshot after those may "
                    "be incomplete, with time NaN)")
        return OutputError(f"writing the run file {str(self.path)!r} failed {action}: "
                           f"{type(exc).__name__}: {exc}; {what}")

    def append(self, recorder, t: float, fields: dict) -> None:
        if self._closed:
            raise OutputError(f"the run file {str(self.path)!r} is closed")
        k = len(recorder.times)
        try:
            if self._nc is None:
                self._create(recorder, t, fields)
            else:
                if not self.part.exists():
                    raise FileNotFoundError(f"{str(self.part)!r} was removed during the run "
                                            "(its folder deleted?)")
                rows = _rows(fields)
                if rows > len(self._nc.dimensions["particle"]):
                    self._grow(rows)
                fields = _padded_fields(fields, len(self._nc.dimensions["particle"]))
                for name, (_, value, _) in fields.items():
                    self._nc[name][k, ...] = value
                self._nc["time"][k] = t  # last: a snapshot cut short may keep time NaN
                self._nc.sync()
        except (OSError, RuntimeError) as exc:
            raise self._failed(recorder, f"at t = {t:g} s", exc) from exc

    def _create(self, recorder, t, fields) -> None:
        import netCDF4

        ds = _run_dataset(recorder.sim, [t], [fields], status="running")
        ds.to_netcdf(self.part, engine="netcdf4", format=STREAM_FORMAT, unlimited_dims=["time"])
        self._nc = netCDF4.Dataset(self.part, "a")

    def _grow(self, rows: int) -> None:
        """Rewrites the file with room for ``rows`` particles and a quarter more (a NetCDF-3
        file's only growing dimension is time): the snapshots so far padded with unused
        rows. Splitting and merging move the count by a few percent, so this is rare."""
        import netCDF4

        old = len(self._nc.dimensions["particle"])
        width = max(rows, old + old // 4)
        self._nc.close()
        self._nc = None
        grown = self.part.with_name(self.part.name + ".grow")
        try:
            self._copy_grown(grown, old, width)
            os.replace(grown, self.part)
        except BaseException:
            # The file as it was stays the one written (the caller reports the failure).
            grown.unlink(missing_ok=True)
            raise
        finally:
            self._nc = netCDF4.Dataset(self.part, "a")

    def _copy_grown(self, grown, old: int, width: int) -> None:
        """Writes the file ``self.part`` with ``old`` particle rows to ``grown`` with
        ``width`` rows, the new ones unused."""
        import netCDF4

        with netCDF4.Dataset(self.part) as src, \
                netCDF4.Dataset(grown, "w", format=STREAM_FORMAT) as dst:
            src.set_auto_maskandscale(False)
            dst.set_auto_maskandscale(False)
            dst.setncatts({a: src.getncattr(a) for a in src.ncattrs()})
            dst.setncattr("title", str(src.getncattr("title")).replace(
                f"up to {old} particles", f"up to {width} particles"))
            for name, d in src.dimensions.items():
                size = None if d.isunlimited() else width if name == "particle" else len(d)
                dst.createDimension(name, size)
            for name, var in src.variables.items():
                attrs = {a: var.getncattr(a) for a in var.ncattrs()}
                out = dst.createVariable(name, var.dtype, var.dimensions,
                                         fill_value=attrs.pop("_FillValue", None))
                out.setncatts(attrs)
                data = var[...]
                if name == "particle":
                    data = np.arange(width, dtype=data.dtype)
                elif "particle" in var.dimensions:
                    axis = var.dimensions.index("particle")
                    pad = [(0, 0)] * data.ndim
                    pad[axis] = (0, width - old)
                    fill = np.nan if data.dtype.kind == "f" else UNUSED_INT
                    data = np.pad(data, pad, constant_values=fill)
                if data.size:
                    out[tuple(slice(0, n) for n in data.shape)] = data

    def close(self, recorder, status: str) -> None:
        if self._closed or self._nc is None:
            self._closed = True
            return
        try:
            self._nc.setncattr("steps", _steps_attribute(recorder.sim.steps))
            self._nc.setncattr("status", status)
            self._nc.close()
            self._nc = None
            if recorder.gauges:
                _gauge_series(recorder.gauges).to_netcdf(self.part, mode="a", engine="netcdf4",
                                                         format=STREAM_FORMAT)
            os.replace(self.part, self.path)
        except (OSError, RuntimeError) as exc:
            raise self._failed(recorder, "when closing it", exc) from exc
        self._closed = True


def _steps_attribute(steps: int):
    """The step count as a NetCDF-3 attribute (which has no 64-bit integers)."""
    return np.int32(steps) if steps < 2**31 else np.float64(steps)


def _set_status(path, status: str) -> None:
    """Sets the ``status`` attribute of a run file, if it can still be written."""
    try:
        import netCDF4

        with netCDF4.Dataset(path, "a") as nc:
            nc.setncattr("status", status)
    except Exception:  # a full disk: the file keeps the status it had ("running")
        pass


def gauges_dataset(gauges, suffix: str = ""):
    """The series of ``gauges`` as an :class:`xarray.Dataset` (``gauge_*`` variables)."""
    xr = require_xarray()
    m, dim = gauges.points.shape
    gt, gg = f"gauge_time{suffix}", f"gauge{suffix}"
    coords = {
        gt: (gt, gauges.t, dict(TIME_ATTRS, long_name="gauge sample time")),
        gg: (gg, np.array(gauges.names, dtype=str),
             {"long_name": "gauge name", "cf_role": "timeseries_id"}),
    }
    for a in range(dim):
        coords[f"gauge_{AXES[a]}{suffix}"] = (gg, gauges.points[:, a], {
            "long_name": f"gauge {AXES[a]} position", "units": "m", "axis": AXES[a].upper(),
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
        attrs = dict(_global_attrs("shallowsph gauge series"), featureType="timeSeries",
                     **attrs)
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
    with scipy), replacing the file only once the new one is complete.

    Raises
    ------
    shallowsph.OutputError
        If the folder is missing or not writable, or the write fails (no ``.part`` file is
        left behind).
    """
    engine = _engine()
    encoding = {}
    if engine in ("netcdf4", "h5netcdf"):
        for name, var in ds.variables.items():
            if var.ndim >= 2 and var.dtype.kind == "f":
                encoding[name] = {"zlib": True, "complevel": 4}
    path = check_output(path)
    tmp = path.with_name(path.name + ".part")
    try:
        ds.to_netcdf(tmp, engine=engine, encoding=encoding)
        os.replace(tmp, path)
    except (OSError, RuntimeError) as exc:
        if tmp.exists():
            tmp.unlink()
        raise OutputError(f"writing {str(path)!r} failed: {type(exc).__name__}: {exc}; the "
                          "Dataset is unchanged, write it elsewhere") from exc
