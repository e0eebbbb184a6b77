"""What closes each side of a scene: the side names, the boundary kinds, and absorbing layers,
a sink -sigma (A - A_out), -sigma (v - v_out) in a strip added outside the physical domain
(Molteni, Grammauta & Vitanza 2013, after Modave et al. 2010)."""

from __future__ import annotations

import math
from typing import Optional, Sequence

from ._checks import boolean, choice, number

__all__ = ["AbsorbingLayer", "PROFILES", "DAMPED", "SIDES", "BOUNDARY_KINDS"]

#: Side names per axis, low side first.
SIDES = (("x-", "x+"), ("y-", "y+"))
#: The kinds of side besides an AbsorbingLayer.
BOUNDARY_KINDS = ("wall", "periodic")

PROFILES = ("shifted_hyperbolic", "hyperbolic", "polynomial", "constant")
DAMPED = ("both", "depth", "velocity")

#: sigma_max = K c / L when not given, for the polynomial and constant profiles, by the
#: scene's dimension. In 1D waves meet the layer normally, and K = 10 is where the discrete
#: layer reflects least (and a bore's current through it is kept best: 0.63 / 2.2 % of h*
#: / u* against 3.1 / 5.5 % at K = 20). In 2D a layer normal to x damps a wave at theta
#: from its normal by exp(-cos(theta) / c int sigma) each way: K = 10 leaves 7.5 % at 75
#: degrees in the continuum, K = 20 0.56 % (docs/absorbing-layers.md).
DEFAULT_SIGMA_SCALE = {1: 10.0, 2: 20.0}
#: The same for a generating layer. Its outer wall cannot move with the wave it prescribes:
#: there the state departs from the target by the whole wave, and that departure reaches the
#: domain damped once by exp(-int sigma / c), which the generated wave lacks: 0.7 % at
#: K = 10 (linear profile), 5e-5 at K = 20 (docs/wave-tank.md).
DEFAULT_SIGMA_SCALE_GENERATING = 20.0


class AbsorbingLayer:
    """An absorbing layer on one side of a scene, ``boundaries={"x+": AbsorbingLayer(3.0)}``.

    The layer of ``width`` is added outside the physical domain, filled with particles at the
    scene's spacing in still water, and closed by a wall at its outer edge. In it the depth A
    and the velocity v relax to the outer state at the rate sigma(xi), xi being the distance
    into the layer; the relaxation is integrated exactly over each step, so no sigma limits the
    time step.

    Parameters
    ----------
    width : float
        Width L of the layer [m]; rounded to a whole number of particle spacings. Two pulse
        (or wave) widths reflect well under 1 %; see docs/absorbing-layers.md.
    profile : {"polynomial", "shifted_hyperbolic", "hyperbolic", "constant"}
        sigma across the layer: ``sigma_max (xi/L)^order``, ``c/(L - xi) - c/L`` (Modave et
        al. 2014; no parameter), ``c/(L - xi)``, or ``sigma_max``; c = sqrt(g A_out). The
        default, linear with sigma_max = 10 c/L in 1D and 20 c/L in 2D, reflected least in
        the study
        (docs/absorbing-layers.md).
    order : float, default 1
        Exponent of the polynomial profile (1 = linear).
    sigma_max : float, optional
        Peak damping rate [1/s] of the polynomial and constant profiles; default ``10 c / L``
        in 1D (continuum reflection exp(-2/c int sigma) = 4.5e-5; the discrete layer's
        floor is lowest there) and ``20 c / L`` in 2D, where a wave at theta from the
        layer's normal is damped by cos(theta) of that: exp(-20 cos(theta)) is 0.56 % at 75
        degrees. A generating layer takes ``20 c / L`` in both: its wave falls short by
        exp(-1/c int sigma) = 5e-5.
    damp : {"both", "depth", "velocity"}
        Which fields the sink acts on. ``"both"`` is the matched form that does not reflect in
        the continuum; the one-sided forms are there to show that they reflect.
    depth_out : float, optional
        Depth the layer relaxes to [m]; default the scene's still-water depth there.
    velocity_out : sequence of float, optional
        Velocity the layer relaxes to [m/s]; default at rest. Only a current along the layer
        is possible (its outer edge is a wall).
    split : bool, default True
        Split-field form (Berenger 1994; Navon et al. 2004): a layer normal to x damps only
        the velocity component u and the part of the depth fed by du/dx, so a wave running
        along the layer is not touched. Matched at every angle of incidence in the continuum;
        the unsplit sponge (``False``) damps all of A and v and is matched only at normal
        incidence. Identical in 1D. All layers of a scene share one choice.
    tangential : float, default 0
        Split form only: the fraction of sigma that also damps the other axes' depth parts and
        velocity components, like a sponge (1 is the unsplit sponge with summed corners). 0
        is Berenger's split layer, which absorbs best; a share was how the layer was kept
        stable before the lattice filter (0.05 left 2.1 % after a 2D radial pulse and 4.3 %
        of a plane wave at 60 degrees). A share is also the only sink of a mean current
        along the layer, which absorbed oblique waves drive (their momentum flux) and the
        split layer otherwise keeps: for runs of thousands of periods with oblique waves,
        0.05 keeps it bounded (docs/wave-tank.md, "Long runs").
    filter : float, default 0.2
        The lattice filter's rate as a share of sigma: in the layer each particle's velocity
        and surface relax to their kernel mean over its neighbours at ``filter * sigma``. It
        damps the lattice's shortest waves (a checkerboard at 96 % of that rate), which
        otherwise grew in 2D split layers over runs of minutes (27-fold in 160 s), and a
        long wave hardly at all (1.4 % of the rate at 25 particles per wavelength). 0 turns
        it off. With the default a 2D radial pulse leaves 0.1 % and the noise left in a
        closed 2D box decays over 600 s (docs/absorbing-layers.md).
    drift : float, default 0
        Split form in 2D only: the share of sigma that damps the slowly varying velocity
        along the layer, the mean current that absorbed oblique waves drive (the split layer
        damps only the normal velocity, so it otherwise keeps their along-layer momentum).
        Each particle's along-layer deviation from the layer's target is low-passed over
        ``drift_time`` and the sink acts on that, so a wave hardly feels it
        (docs/wave-tank.md, "Long runs").
    drift_time : float, default 10
        The drift sink's low-pass time, in crossing times of the layer, width / sqrt(g
        depth_out) (about a wave period for a layer one wavelength wide); the widest
        layer's sets it for the scene.
    incident : RegularWave, IrregularWave or callable, optional
        A wave for the layer to generate (a wave maker): the layer relaxes to still water
        plus this wave instead of still water, so the wave enters the domain while what the
        domain sends back is absorbed as before (a relaxation zone; docs/wave-tank.md).
        Its wavelength must span at least 10 particle spacings. Any other wave is a callable
        ``incident(points, t) -> (eta, velocity)``: ``points`` (M, dim) [m] are the positions
        of the particles in the layer, ``t`` [s] the time; it returns the surface above the
        still level (M,) [m] and the velocity (M, dim) [m/s] of the wave there (see
        :class:`shallowsph.waves.WaveField`). It is called twice a step.

    References
    ----------
    D. Molteni, R. Grammauta, E. Vitanza, Simple absorbing layer conditions for shallow wave
    simulations with Smoothed Particle Hydrodynamics, Ocean Engineering 62 (2013).
    A. Modave, E. Deleersnijder, E. Delhez, On the parameters of absorbing layers for shallow
    water models, Ocean Dynamics 60 (2010) 65-79.
    """

    def __init__(
        self,
        width: float,
        profile: str = "polynomial",
        order: float = 1.0,
        sigma_max: Optional[float] = None,
        damp: str = "both",
        depth_out: Optional[float] = None,
        velocity_out: Optional[Sequence[float]] = None,
        split: bool = True,
        tangential: float = 0.0,
        filter: float = 0.2,
        incident=None,
        drift: float = 0.1,
        drift_time: float = 30.0,
    ):
        self.width = number("width", width, low=0.0, low_open=True)
        self.profile = choice("profile", profile, PROFILES)
        self.damp = choice("damp", damp, DAMPED)
        self.order = number("order", order, low=0.0)
        self.sigma_max = number("sigma_max", sigma_max, low=0.0, optional=True)
        self.depth_out = number("depth_out", depth_out, low=0.0, low_open=True, optional=True)
        if velocity_out is not None:
            if isinstance(velocity_out, (str, bytes)) or not hasattr(velocity_out, "__iter__"):
                raise TypeError(f"`velocity_out` must be a sequence of numbers such as "
                                f"(0.0, 0.5), got {velocity_out!r}")
            velocity_out = tuple(number(f"velocity_out[{i}]", v)
                                 for i, v in enumerate(velocity_out))
        self.velocity_out = velocity_out
        self.split = boolean("split", split)
        self.tangential = number("tangential", tangential, low=0.0, high=1.0)
        self.filter = number("filter", filter, low=0.0)
        self.drift = number("drift", drift, low=0.0)
        self.drift_time = number("drift_time", drift_time, low=0.0, low_open=True)
        from .waves import _Wave

        if incident is not None and not (isinstance(incident, _Wave) or callable(incident)):
            raise TypeError(
                f"`incident` must be a wave such as ss.RegularWave(amplitude=0.01, period=4.0) "
                f"or ss.IrregularWave.jonswap(hs, tp), or a callable (points, t) -> (eta, "
                f"velocity), got {type(incident).__name__}"
            )
        self.incident = incident

    def sigma(self, xi, gravity: float = 9.81, depth_out: float = 1.0,
              dim: Optional[int] = None):
        """sigma(xi) [1/s] at distances ``xi`` into the layer [m] (array or float), in a
        scene of dimension ``dim`` (needed only for the default sigma_max)."""
        import numpy as np

        xi = np.clip(np.asarray(xi, dtype=float), 0.0, self.width)
        length = self.width
        c = math.sqrt(gravity * (self.depth_out or depth_out))
        gap = np.maximum(length - xi, 1e-9 * length)
        if self.profile == "shifted_hyperbolic":
            return c / gap - c / length
        if self.profile == "hyperbolic":
            return c / gap
        sigma_max = self.resolved_sigma_max(c, dim)
        if self.profile == "constant":
            return np.full_like(xi, sigma_max)
        return sigma_max * (xi / length) ** self.order

    def resolved_sigma_max(self, c: float, dim: Optional[int] = None) -> float:
        """sigma_max [1/s] in a scene of dimension ``dim``, with the default filled in:
        ``10 c / L`` in 1D, ``20 c / L`` in 2D and for a generating layer."""
        if self.sigma_max is not None:
            return self.sigma_max
        if self.incident is not None:
            return DEFAULT_SIGMA_SCALE_GENERATING * c / self.width
        if dim not in DEFAULT_SIGMA_SCALE:
            raise ValueError(
                f"the default sigma_max depends on the scene's dimension (10 c/L in 1D, 20 c/L "
                f"in 2D): pass dim=1 or dim=2, got {dim!r}"
            )
        return DEFAULT_SIGMA_SCALE[dim] * c / self.width

    def continuum_reflection(self, gravity: float = 9.81, depth_out: float = 1.0,
                             dim: Optional[int] = None) -> float:
        """R = exp(-2/c int_0^L sigma dxi): reflection of the continuum layer with a wall behind
        it, for a normally incident linear wave: the wave decays as exp(-1/c int sigma) each way
        (docs/absorbing-layers.md, "Profile and sigma_max"); at theta from the normal,
        R^cos(theta). 0 for the hyperbolas, whose integral diverges. ``dim`` is the scene's
        dimension, needed only for the default sigma_max."""
        if self.profile in ("hyperbolic", "shifted_hyperbolic"):
            return 0.0
        c = math.sqrt(gravity * (self.depth_out or depth_out))
        s = self.resolved_sigma_max(c, dim)
        integral = s * self.width / (self.order + 1.0 if self.profile == "polynomial" else 1.0)
        return math.exp(-2.0 * integral / c)

    def __repr__(self) -> str:
        return (
            f"AbsorbingLayer(width={self.width}, profile={self.profile!r}, order={self.order}, "
            f"sigma_max={self.sigma_max}, damp={self.damp!r}, depth_out={self.depth_out}, "
            f"velocity_out={self.velocity_out}, split={self.split}, tangential={self.tangential}, "
            f"filter={self.filter}, drift={self.drift}, drift_time={self.drift_time}"
            + ("" if self.incident is None else f", incident={self.incident!r}") + ")"
        )

    def __eq__(self, other) -> bool:
        return isinstance(other, AbsorbingLayer) and vars(self) == vars(other)

