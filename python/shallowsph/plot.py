"""Figures (matplotlib, the optional extra ``shallowsph[plot]``).

- :func:`profiles`: 1D surface profiles at intervals, stacked (the paper's Fig. 2 style);
- :func:`surface`: a 2D map of the surface elevation with the absorbing layers outlined;
- :func:`gauge_series`: gauge time series;
- :func:`reflection`: a reflection coefficient against a swept parameter;
- :func:`paper_pulse`: the default scene's figure (the paper's Figs. 1 and 2).

Each takes an optional ``ax`` and returns the Axes (or the Figure) it drew on; none of them
chooses a backend or shows a window, so they work in scripts, notebooks and tests alike.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

__all__ = ["profiles", "surface", "gauge_series", "reflection", "paper_pulse", "save"]


def _plt():
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        raise ImportError("plots need matplotlib: pip install 'shallowsph[plot]'") from None
    return plt


def _axes(ax, figsize=(7, 4)):
    if ax is not None:
        return ax
    plt = _plt()
    _, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return ax


def save(fig_or_ax, path, dpi: int = 110) -> None:
    """Saves the figure of ``fig_or_ax`` to ``path`` and closes it."""
    plt = _plt()
    fig = getattr(fig_or_ax, "figure", fig_or_ax)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def _dataset(data):
    """A run Dataset from a Dataset or a path; anything else unchanged."""
    import os

    if isinstance(data, (str, os.PathLike)):
        import xarray as xr

        with xr.open_dataset(data) as ds:
            return ds.load()
    return data


def _shade_layers_1d(ax, attrs) -> None:
    lo, hi = np.atleast_1d(attrs.get("lo", [])), np.atleast_1d(attrs.get("hi", []))
    blo, bhi = np.atleast_1d(attrs.get("box_lo", [])), np.atleast_1d(attrs.get("box_hi", []))
    if len(lo) != 1 or len(blo) != 1:
        return
    first = True
    for a, b in ((blo[0], lo[0]), (hi[0], bhi[0])):
        if b - a > 0:
            ax.axvspan(a, b, color="0.85", zorder=0, label="absorbing layer" if first else None)
            first = False


def profiles(data, times: Optional[Sequence[float]] = None, *, ax=None, offset: Optional[float] = None,
             layers: bool = True, label_times: bool = True, **line):
    """1D surface profiles at several times, stacked downwards (the paper's Fig. 2 style).

    Parameters
    ----------
    data : xarray.Dataset or path
        A 1D run file (``sim.run(..., every=dt, output=...)``).
    times : sequence of float, optional
        Which snapshots (nearest); default all.
    ax : matplotlib Axes, optional
    offset : float, optional
        Vertical shift between profiles [m]; default 1.2 times the largest |eta|. ``0``
        overlays them.
    layers : bool, default True
        Shade the absorbing layers and include their particles.
    label_times : bool, default True
        Write ``t = ...`` next to each profile.
    **line
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ds = _dataset(data)
    if int(ds.attrs.get("dim", 1)) != 1 or "y" in ds.coords:
        raise ValueError("profiles() draws 1D runs; use surface() for 2D")
    ax = _axes(ax)
    t_all = ds["time"].values
    idx = range(len(t_all)) if times is None else [int(np.argmin(np.abs(t_all - t))) for t in times]
    idx = list(dict.fromkeys(idx))
    eta = ds["eta"].values
    x = ds["x"].values
    in_layer = ds["in_layer"].values.astype(bool) if "in_layer" in ds else np.zeros_like(eta, bool)
    amp = float(np.nanmax(np.abs(eta[idx]))) if len(idx) else 1.0
    step = 1.2 * (amp if amp > 0 else 1.0) if offset is None else float(offset)
    style = {"color": "C0", "lw": 1.0}
    style.update(line)
    # Over a bed (issue 15) each profile has its bed under it: the bed beneath the particles
    # (the run file's `bed`), relative to the still level as eta is.
    bed = ds["bed"].values - float(ds.attrs.get("level", 0.0)) if "bed" in ds else None
    for k, i in enumerate(idx):
        keep = np.ones(len(x[i]), bool) if layers else ~in_layer[i]
        keep &= np.isfinite(x[i])
        order = np.argsort(x[i][keep])
        shift = -step * k
        ax.plot(x[i][keep][order], eta[i][keep][order] + shift, **style)
        if bed is not None:
            ax.plot(x[i][keep][order], bed[i][keep][order] + shift, color="0.45", lw=0.8,
                    label="bed (under the water)" if k == 0 else None)
        if label_times:
            ax.text(float(np.nanmax(x[i])), shift + 0.15 * step if step else shift,
                    f"t = {t_all[i]:.3g} s", ha="right", va="bottom", fontsize=8)
    if layers:
        _shade_layers_1d(ax, ds.attrs)
    ax.set(xlabel="x [m]", ylabel="surface elevation [m]" + (" (offset per time)" if step else ""))
    if step and len(idx) > 1:
        ax.set_yticks([])
    return ax


def _outline(ax, attrs) -> None:
    import matplotlib.patches as mpatches

    lo, hi = np.asarray(attrs["lo"], float), np.asarray(attrs["hi"], float)
    blo, bhi = np.asarray(attrs["box_lo"], float), np.asarray(attrs["box_hi"], float)
    if np.any(blo < lo) or np.any(bhi > hi):
        ax.add_patch(mpatches.Rectangle(blo, *(bhi - blo), fill=False, ec="0.3", lw=0.8, ls="--",
                                        label="computational box (layers)"))
    ax.add_patch(mpatches.Rectangle(lo, *(hi - lo), fill=False, ec="k", lw=1.2,
                                    label="physical domain"))
    # Hatch the layer strips.
    for a in range(2):
        for low_side in (True, False):
            a0, a1 = (blo[a], lo[a]) if low_side else (hi[a], bhi[a])
            if a1 - a0 <= 0:
                continue
            corner = blo.copy()
            size = bhi - blo
            corner[a], size[a] = a0, a1 - a0
            ax.add_patch(mpatches.Rectangle(corner, *size, fill=False, ec="0.5", lw=0,
                                            hatch="///", alpha=0.5))


def surface(data, time: Optional[float] = None, *, ax=None, layers: bool = True, cmap: str = "RdBu_r",
            vmax: Optional[float] = None, colorbar: bool = True):
    """A 2D map of the surface elevation, with the physical domain and layers outlined.

    Parameters
    ----------
    data : Simulation, xarray.Dataset or path
        A 2D simulation (its current state) or run file.
    time : float, optional
        Which snapshot of a run file (nearest); default the last.
    ax : matplotlib Axes, optional
    layers : bool, default True
        Include the layers' particles and outline the layers.
    cmap : str, default "RdBu_r"
    vmax : float, optional
        Colour range +-vmax [m]; default the largest |eta| shown.
    colorbar : bool, default True

    Returns
    -------
    matplotlib.axes.Axes
    """
    if callable(getattr(data, "particles", None)):  # a Simulation (a Dataset's are arrays)
        sim = data
        if sim.dim != 2:
            raise ValueError("surface() draws 2D runs; use profiles() for 1D")
        p = sim.particles()
        pos = np.asarray(p["position"], float)
        eta = np.asarray(p["depth"], float) - sim.scene.still_depth(pos)
        in_layer = np.asarray(p["in_layer"], bool)
        scene = sim.scene
        attrs = {"lo": scene.lo, "hi": scene.hi, "box_lo": scene.box_lo, "box_hi": scene.box_hi}
        t = sim.time
    else:
        ds = _dataset(data)
        if "y" not in ds.coords:
            raise ValueError("surface() draws 2D runs; use profiles() for 1D")
        t_all = ds["time"].values
        i = len(t_all) - 1 if time is None else int(np.argmin(np.abs(t_all - time)))
        pos = np.stack([ds["x"].values[i], ds["y"].values[i]], axis=1)
        eta = ds["eta"].values[i].astype(float)
        in_layer = ds["in_layer"].values[i].astype(bool)
        attrs = ds.attrs
        t = float(t_all[i])
    keep = np.ones(len(pos), bool) if layers else ~in_layer
    ax = _axes(ax, figsize=(6.4, 5.2))
    vmax = float(np.nanmax(np.abs(eta[keep]))) if vmax is None else float(vmax)
    vmax = vmax if vmax > 0 else 1e-12
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(pos[keep, 0], pos[keep, 1])
    art = ax.tripcolor(tri, eta[keep], shading="gouraud", cmap=cmap, vmin=-vmax, vmax=vmax)
    if layers:
        _outline(ax, attrs)
    ax.set_aspect("equal")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=f"surface elevation, t = {t:.3g} s")
    if colorbar:
        ax.figure.colorbar(art, ax=ax, label="eta [m]", shrink=0.85)
    return ax


def gauge_series(gauges, *, ax=None, variable: str = "eta", names: Optional[Sequence[str]] = None):
    """Gauge time series, one line per gauge.

    Parameters
    ----------
    gauges : Gauges, xarray.Dataset or path
        Recorded gauges, or a run file with ``gauge_*`` variables.
    variable : {"eta", "depth", "u", "v"}
        What to draw: the elevation, the depth, or a velocity component.
    names : sequence of str, optional
        Only these gauges.

    Returns
    -------
    matplotlib.axes.Axes
    """
    labels = {"eta": "surface elevation [m]", "depth": "water depth [m]",
              "u": "x velocity [m/s]", "v": "y velocity [m/s]"}
    if variable not in labels:
        raise ValueError(f"`variable` must be one of {tuple(labels)}, got {variable!r}")
    if callable(getattr(gauges, "record", None)):  # Gauges (a Dataset's are arrays)
        t = gauges.t
        if variable in ("u", "v"):
            comp = "uv".index(variable)
            if comp >= gauges.points.shape[1]:
                raise ValueError("`variable` 'v' needs a 2D run")
            values = gauges.u[:, :, comp]
        else:
            values = getattr(gauges, variable)
        gauge_names = gauges.names
        points = gauges.points
    else:
        ds = _dataset(gauges)
        if "gauge_time" not in ds.dims:
            raise ValueError("the Dataset has no gauge series (gauge_* variables)")
        t = ds["gauge_time"].values
        values = ds[f"gauge_{variable}"].values
        # The names are the gauge coordinate (older run files: `gauge_name`).
        names_var = "gauge_name" if "gauge_name" in ds else "gauge"
        gauge_names = [str(n) for n in ds[names_var].values]
        points = np.stack([ds[f"gauge_{a}"].values for a in "xy" if f"gauge_{a}" in ds], axis=1)
    ax = _axes(ax, figsize=(7, 3.6))
    for k, n in enumerate(gauge_names):
        if names is not None and n not in names:
            continue
        where = ", ".join(f"{v:g}" for v in points[k])
        ax.plot(t, values[:, k], lw=1.0, label=f"{n} at ({where}) m")
    ax.set(xlabel="t [s]", ylabel=labels[variable])
    ax.legend(fontsize=8)
    return ax


def reflection(data, parameter: Optional[str] = None, *, variable: str = "amplitude",
               hue: Optional[str] = None, ax=None, logy: bool = True, percent: bool = True):
    """A reflection coefficient against a swept parameter (e.g. the layer width).

    Parameters
    ----------
    data : xarray.Dataset
        A :func:`shallowsph.sweep` result (its ``fn`` returned a
        :class:`~shallowsph.Reflection` or a dict with ``variable``).
    parameter : str, optional
        The x axis; default the first dimension.
    variable : str, default "amplitude"
        The variable to draw (``"amplitude"`` for R_A, ``"energy"`` for R_E).
    hue : str, optional
        A second dimension: one line per value; default the other dimension, if any.
    logy : bool, default True
    percent : bool, default True
        Draw ``amplitude`` in percent.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if variable not in data:
        raise ValueError(f"the Dataset has no variable {variable!r}; it has {list(data.data_vars)}")
    da = data[variable]
    dims = list(da.dims)
    parameter = parameter or dims[0]
    if parameter not in dims:
        raise ValueError(f"`parameter` must be one of {dims}, got {parameter!r}")
    others = [d for d in dims if d != parameter]
    if hue is None and others:
        hue = others[0]
    rest = [d for d in others if d != hue]
    if rest:
        raise ValueError(f"reflection() draws up to two dimensions; select {rest} first "
                         "(data.sel(...))")
    scale = 100.0 if (percent and variable == "amplitude") else 1.0
    ax = _axes(ax, figsize=(6, 4))
    x = da[parameter].values
    if hue is None:
        ax.plot(x, scale * da.values, "o-")
    else:
        for v in da[hue].values:
            ax.plot(x, scale * da.sel({hue: v}).transpose(parameter).values, "o-", label=f"{hue} = {v}")
        ax.legend(fontsize=8)
    if logy:
        ax.set_yscale("log")
    ylabel = {"amplitude": "R_A: reflected / incident amplitude",
              "energy": "R_E: reflected / initial wave energy"}.get(variable, variable)
    ax.set(xlabel=parameter, ylabel=ylabel + (" [%]" if scale == 100.0 else ""))
    ax.grid(True, which="both", alpha=0.3)
    return ax


def paper_pulse(result):
    """The default scene's figure: the paper's Fig. 1 and Fig. 2 side by side.

    Parameters
    ----------
    result : shallowsph.experiments.PaperPulse or xarray.Dataset
        What :func:`shallowsph.experiments.paper_pulse_1d` returned, or its Dataset
        (:func:`shallowsph.io.paper_pulse_dataset`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    if hasattr(result, "eta") and isinstance(result.eta, dict):
        x, t, eta = result.x, result.t, result.eta
        refl, left = result.reflection, result.energy_left
    else:
        ds = _dataset(result)
        x, t = ds["x"].values, ds["time"].values
        eta = {str(r): ds["eta"].sel(run=r).values for r in ds["run"].values}
        refl, left = float(ds.attrs["reflection"]), float(ds.attrs["energy_left"])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 4.6), constrained_layout=True)
    last = len(t) - 1
    ax1.plot(x, eta["wall"][0], "k-", lw=1.6, label="initial pulse")
    ax1.plot(x, eta["wall"][last], "k--", lw=1.0, label=f"walls, t = {t[last]:.1f} s")
    ax1.plot(x, eta["infinity"][last], "k:", lw=1.4, label="infinity")
    ax1.plot(x, eta["layer"][last], "C3-", lw=1.0, label="absorbing layers")
    ax1.set(xlabel="x [m]", ylabel="surface elevation [m]",
            title="Fig. 1: walls reflect, layers absorb like infinity")
    ax1.legend(loc="upper left", fontsize=8)
    amp = max(float(np.max(np.abs(eta["wall"][0]))), 1e-12)
    for k, tk in enumerate(t):
        shift = -1.2 * amp * k
        ax2.plot(x, eta["wall"][k] + shift, "k--", lw=0.8)
        ax2.plot(x, eta["layer"][k] + shift, "C3-", lw=1.8 if k == 0 else 1.0)
        ax2.text(x[-1], shift + 0.15 * amp, f"t = {tk:.1f} s", ha="right", fontsize=8)
    interval = float(t[1] - t[0]) if len(t) > 1 else 0.0
    ax2.set(xlabel="x [m]", yticks=[],
            title=f"Fig. 2: every {interval:.3g} s; dashed walls, solid layers")
    fig.suptitle(
        f"shallowsph: 1D pulse at 3/4 X; layer reflection {100 * refl:.3f} % of the "
        f"incident amplitude, energy left {left:.1e}", fontsize=10)
    return fig
