"""The paper's experiment as a function: a 1D pulse at 3/4 of the domain, run between walls,
with absorbing layers, and on an 'infinite' domain (Molteni et al. 2013, Figs. 1 and 2)."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Optional

import numpy as np

from .layers import AbsorbingLayer
from .reflection import infinity_scene
from .scene import Scene
from .shapes import shape
from .simulation import Simulation

__all__ = ["PaperPulse", "paper_pulse_1d"]


@dataclasses.dataclass
class PaperPulse:
    """Profiles of the three runs of :func:`paper_pulse_1d`.

    Attributes
    ----------
    x : numpy.ndarray, shape (M,)
        Sample points in the physical domain [m].
    t : numpy.ndarray, shape (T,)
        Frame times [s].
    eta : dict of str -> numpy.ndarray, shape (T, M)
        Surface elevation [m] of the ``"wall"``, ``"layer"`` and ``"infinity"`` runs.
    reflection : float
        max |eta_layer - eta_infinity| over the last frames / the incident half amplitude.
    energy_left : float
        Wave energy left in the layered run's domain at the end over its initial value.
    volume_budget_error : float
        |volume - (initial + exchanged)| / initial for the layered run (round-off).
    steps, wall_time, particles : dict of str -> float
        Steps, seconds and particle counts of each run.
    scene : Scene
        The layered scene.
    """

    x: np.ndarray
    t: np.ndarray
    eta: dict
    reflection: float
    energy_left: float
    volume_budget_error: float
    steps: dict
    wall_time: dict
    particles: dict
    scene: Scene


def paper_pulse_1d(
    length: float = 100.0,
    dx: float = 0.1,
    depth: float = 1.0,
    amplitude: float = 0.01,
    width: Optional[float] = None,
    layer: Optional[AbsorbingLayer] = None,
    frame_interval: float = 7.4,
    frames: int = 5,
    **options,
) -> PaperPulse:
    """Runs the paper's 1D experiment: a Gaussian pulse of ``amplitude`` at 3/4 of the domain.

    Parameters
    ----------
    length : float
        Physical domain [0, length] [m].
    dx : float
        Particle spacing [m].
    depth : float
        Still-water depth H0 [m].
    amplitude : float
        Pulse height [m].
    width : float, optional
        Gaussian width w in exp(-((x - x_c)/w)^2) [m]; default the paper's "A = 9h" with
        h = 1.3 dx.
    layer : AbsorbingLayer, optional
        The layer on both ends; default ``AbsorbingLayer(2 w)``.
    frame_interval : float
        Time between profiles [s] (the paper's Fig. 2: 7.4 s).
    frames : int
        Number of profiles after the initial one.
    **options
        Passed to each :class:`Simulation`.
    """
    width = 9 * 1.3 * dx if width is None else float(width)
    layer = AbsorbingLayer(2 * width) if layer is None else layer
    center = 0.75 * length

    # A shape, not a function, so that the scene can be written to TOML (the run file's
    # `scene` attribute): amplitude exp(-((x - center) / width)^2).
    eta = shape("gaussian", center=[center], width=width, amplitude=amplitude)
    common = dict(lo=(0.0,), hi=(length,), dx=dx, depth=depth, eta=eta)
    until = frame_interval * frames
    layered = Scene(**common, boundaries={"x-": layer, "x+": layer})
    scenes = {
        "wall": Scene(**common, boundaries={"x-": "wall", "x+": "wall"}),
        "layer": layered,
        "infinity": infinity_scene(layered, until),
    }
    # The same options for the three runs: the default scheme does not change with a
    # boundary, so the comparison sees only the layer.
    sims = {name: Simulation(scene, **options) for name, scene in scenes.items()}
    x = (np.arange(int(round(length / dx))) + 0.5) * (length / int(round(length / dx)))
    times = frame_interval * np.arange(frames + 1)
    eta_out = {name: [] for name in sims}
    seconds = {name: 0.0 for name in sims}
    for t in times:
        for name, sim in sims.items():
            start = time.perf_counter()
            sim.run(until=float(t))
            seconds[name] += time.perf_counter() - start
            eta_out[name].append(sim.depth_at(x[:, None]) - depth)
    eta_out = {k: np.array(v) for k, v in eta_out.items()}
    late = times >= 2 * length * 0.25 / math.sqrt(9.81 * depth)
    late = late if np.any(late) else times == times[-1]
    reflection = float(np.max(np.abs(eta_out["layer"][late] - eta_out["infinity"][late])))
    layer_sim = sims["layer"]
    d = layer_sim.diagnostics()
    d0 = layer_sim.initial_diagnostics
    budget = abs(d["volume"] - (d0["volume"] + d["volume_exchanged"])) / d0["volume"]
    return PaperPulse(
        x=x,
        t=times,
        eta=eta_out,
        reflection=reflection / (0.5 * amplitude),
        energy_left=d["wave_energy"] / d0["wave_energy"],
        volume_budget_error=budget,
        steps={k: s.steps for k, s in sims.items()},
        wall_time=seconds,
        particles={k: len(s) for k, s in sims.items()},
        scene=layered,
    )


def plot_paper_pulse(result: PaperPulse, path: str) -> None:
    """Writes the seed's Fig. 1 and Fig. 2 side by side to ``path`` (PNG); see
    :func:`shallowsph.plot.paper_pulse`."""
    import matplotlib

    matplotlib.use("Agg")
    from . import plot

    plot.save(plot.paper_pulse(result), path)
