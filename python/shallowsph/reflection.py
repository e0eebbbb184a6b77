"""Measuring absorbing layers: the layered run against the paper's 'infinity' reference."""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np

from ._checks import number
from .layers import AbsorbingLayer
from .scene import Scene
from .simulation import Simulation

__all__ = ["reflection", "infinity_scene", "Reflection"]


@dataclasses.dataclass
class Reflection:
    """What :func:`reflection` measured.

    Attributes
    ----------
    amplitude : float
        R_A: the largest |eta_layer - eta_infinity| over the physical domain in the window,
        over the incident amplitude.
    energy : float
        R_E: the largest energy of the difference field, sum a (g d_eta^2 + H |d_v|^2) / 2 over
        the physical domain in the window, over the initial wave energy.
    incident : float
        Incident amplitude [m]: the largest |eta_infinity| at the layers' inner edges.
    t : numpy.ndarray, shape (T,)
        Sample times [s].
    points : numpy.ndarray, shape (M, dim)
        Sample points [m] (the physical domain's lattice unless given).
    eta, eta_reference : numpy.ndarray, shape (T, M)
        Surface elevation of the layered and the reference run [m].
    residual_energy : numpy.ndarray, shape (T,)
        Energy of the difference field over the initial wave energy.
    wave_energy : numpy.ndarray, shape (T,)
        Wave energy left in the layered run's physical domain over its initial value.
    window : tuple of float
        The time window [s] R_A and R_E were taken over.
    layer_share : float
        Fraction of the layered run's particles that are in the layers (its extra cost).
    """

    amplitude: float
    energy: float
    incident: float
    t: np.ndarray
    points: np.ndarray
    eta: np.ndarray
    eta_reference: np.ndarray
    residual_energy: np.ndarray
    wave_energy: np.ndarray
    window: tuple
    layer_share: float


def _restricted(f, scene: Scene, shape_tail: tuple):
    """``f`` inside the scene's physical domain and 0 outside (as the layered scene has it)."""
    if f is None:
        return None

    def g(p):
        inside = scene.in_domain(p)
        out = np.zeros((len(p),) + shape_tail)
        if np.any(inside):
            value = f(p[inside]) if callable(f) else f
            out[inside] = np.broadcast_to(np.asarray(value, dtype=float), (int(inside.sum()),) + shape_tail)
        return out

    return g


def infinity_scene(scene: Scene, until: float) -> Scene:
    """The scene on a domain so large that nothing reflected returns before ``until``.

    Each side with a layer is moved out by ``c_max until / 2`` plus a kernel's reach (a wall
    there reflects, but the echo is back at the physical domain only after ``until``), on the
    same lattice, and the initial disturbance is kept inside the original physical domain.
    """
    spacing = scene.spacing
    lo, hi = list(scene.lo), list(scene.hi)
    state = scene.initial_state()
    speed = float(np.max(np.sqrt(scene.gravity * state["depth"]) + np.linalg.norm(state["velocity"], axis=1)))
    boundaries = {}
    for side, kind in scene.boundaries.items():
        axis, high = (0 if side[0] == "x" else 1), side[1] == "+"
        if isinstance(kind, AbsorbingLayer):
            extra = math.ceil((0.5 * speed * until + 4 * spacing[axis]) / spacing[axis]) * spacing[axis]
            if high:
                hi[axis] += extra
            else:
                lo[axis] -= extra
            boundaries[side] = "wall"
        else:
            boundaries[side] = kind
    return Scene(lo=tuple(lo), hi=tuple(hi), dx=scene.dx, depth=scene.depth,
                 eta=_restricted(scene.eta, scene, ()),
                 velocity=_restricted(scene.velocity, scene, (scene.dim,)),
                 boundaries=boundaries, gravity=scene.gravity)


def reflection(
    scene: Scene,
    until: float,
    *,
    every: Optional[float] = None,
    window: Optional[Sequence[float]] = None,
    points=None,
    **options,
) -> Reflection:
    """Runs ``scene`` (with layers) and its 'infinity' reference, and compares them.

    The reference is :func:`infinity_scene`: the same solver on a domain large enough that
    nothing returns, which is the paper's comparison (Molteni et al. 2013, Fig. 1). Any
    difference over the physical domain is what the layers reflected.

    Parameters
    ----------
    scene : Scene
        A scene with at least one :class:`AbsorbingLayer`.
    until : float
        End time [s].
    every : float, optional
        Sampling interval [s]; default ``until / 200``.
    window : (float, float), optional
        Time window for R_A and R_E [s]; default the whole run.
    points : array_like, shape (M, dim), optional
        Where to compare; default the physical domain's particle lattice.
    **options
        Passed to both :class:`Simulation` s.

    Returns
    -------
    Reflection
    """
    if not scene.layers:
        raise ValueError("`scene` has no AbsorbingLayer; give one in `boundaries`")
    until = number("until", until, low=0.0, low_open=True)
    every = until / 200 if every is None else number("every", every, low=0.0, low_open=True)
    window = (0.0, until) if window is None else (float(window[0]), float(window[1]))
    reference_scene = infinity_scene(scene, until)
    layered = Simulation(scene, **options)
    # The same solver on both sides: 'auto' choices follow the layered run.
    same = dict(options, formulation=layered.options["formulation"],
                pressure=layered.options["pressure"])
    reference = Simulation(reference_scene, **same)
    if points is None:
        lattice = scene.lattice()
        points = lattice[scene.in_domain(lattice)]
    points = np.asarray(points, dtype=float)
    cell = math.prod(scene.spacing)
    still = scene.still_depth(points)
    # Points next to each layer's inner edge measure the incident wave.
    edge = np.zeros(len(points), dtype=bool)
    for spec in scene.layer_specs():
        distance = np.abs(points[:, spec["axis"]] - spec["inner"])
        edge |= distance <= 1.5 * scene.spacing[spec["axis"]]
    times = np.arange(0.0, until + 0.5 * every, every)
    times[-1] = min(times[-1], until)
    eta, eta_ref, residual, wave = [], [], [], []
    e0 = layered.diagnostics()["wave_energy"]
    for t in times:
        layered.run(until=t)
        reference.run(until=t)
        a, b = layered.sample(points), reference.sample(points)
        d_eta = a["depth"] - b["depth"]
        d_v = a["velocity"] - b["velocity"]
        eta.append(a["depth"] - still)
        eta_ref.append(b["depth"] - still)
        residual.append(0.5 * cell * np.sum(scene.gravity * d_eta**2 + still * np.sum(d_v**2, axis=1)) / e0)
        wave.append(layered.diagnostics()["wave_energy"] / e0)
    eta, eta_ref = np.array(eta), np.array(eta_ref)
    residual, wave = np.array(residual), np.array(wave)
    incident = float(np.max(np.abs(eta_ref[:, edge]))) if np.any(edge) else float(np.max(np.abs(eta_ref)))
    if not incident > 0:
        raise ValueError(
            f"no wave reached the layers by `until` = {until} s (the reference run is still at "
            "the layers' inner edges); run longer"
        )
    in_window = (times >= window[0]) & (times <= window[1])
    amplitude = float(np.max(np.abs(eta - eta_ref)[in_window])) / incident
    in_layer = layered.particles()["in_layer"]
    return Reflection(
        amplitude=amplitude,
        energy=float(np.max(residual[in_window])),
        incident=incident,
        t=times,
        points=points,
        eta=eta,
        eta_reference=eta_ref,
        residual_energy=residual,
        wave_energy=wave,
        window=window,
        layer_share=float(np.mean(in_layer)),
    )
