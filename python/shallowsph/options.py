"""The options of a :class:`~shallowsph.Simulation`, declared once, and what reaches the core.

:data:`OPTIONS` lists every keyword of ``Simulation(scene, **options)`` with its default and
what it allows; :data:`PRESETS` what each preset sets; :func:`resolve` checks a set of
keywords, applies the preset and the ``"auto"`` rules. ``Simulation``'s signature, the scene
files' ``[simulation]`` table and checkpoints all read the options from here.

:func:`core_layout` and :func:`core_arguments` build the compiled core's constructor arguments
(``CoreSimulation`` and ``CoreSimulation.restore``, rust/python/src/simulation.rs): the one
place that knows how the Python side passes a scene and its options to Rust.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any, Mapping, Optional

from . import _checks

__all__ = ["Option", "OPTIONS", "NAMES", "DEFAULTS", "PRESETS", "resolve", "core_options",
           "core_layout", "core_arguments"]


@dataclasses.dataclass(frozen=True)
class Option:
    """One keyword of :class:`~shallowsph.Simulation`.

    ``choices`` lists the allowed values of a choice; a number has bounds ``low``/``high``
    (``low_open``: strictly above ``low``); ``kind`` is "choice", "number", "int" or "bool";
    ``optional`` lets None through; ``core`` says whether the compiled core takes it in its
    options (``precision`` and ``preset`` are handled in Python).
    """

    name: str
    default: Any
    kind: str = "choice"
    choices: tuple = ()
    low: Optional[float] = None
    high: Optional[float] = None
    low_open: bool = False
    optional: bool = False
    core: bool = True

    def check(self, value):
        """``value`` checked and converted, or TypeError/ValueError naming the option."""
        if self.kind == "choice":
            return _checks.choice(self.name, value, self.choices)
        if self.kind == "number":
            return _checks.number(self.name, value, low=self.low, high=self.high,
                                  low_open=self.low_open, optional=self.optional)
        if self.kind == "int":
            return _checks.integer(self.name, value, low=self.low, optional=self.optional)
        return _checks.boolean(self.name, value, optional=self.optional)


#: Presets: what each sets (measured in docs/tradeoffs.md), where left at the defaults.
PRESETS = {
    "fast": dict(kernel="cubic_spline", cfl=0.6),
    "balanced": dict(),
    "accurate": dict(kernel="wendland_c4", cfl=0.2),
}

#: Every keyword of ``Simulation(scene, **options)``, in the order of its signature; their
#: meaning is documented on :class:`~shallowsph.Simulation`.
OPTIONS = (
    Option("kernel", "wendland_c2", choices=("wendland_c2", "cubic_spline", "wendland_c4")),
    Option("smoothing", 1.3, "number", low=0.8, high=4.0),
    Option("threads", None, "int", low=1, optional=True),
    Option("cfl", 0.3, "number", low=0.0, high=1.0, low_open=True),
    Option("formulation", "auto", choices=("auto", "summation", "continuity", "riemann")),
    Option("smoothing_length", "auto", choices=("auto", "variable", "fixed")),
    Option("pressure", "auto", choices=("auto", "blended", "symmetric", "difference")),
    Option("viscosity", "monaghan", choices=("monaghan", "lax_friedrichs", "none")),
    Option("alpha", 1.0, "number", low=0.0),
    Option("switch", "morris_monaghan", choices=("morris_monaghan", None)),
    Option("alpha_min", None, "number", low=0.0, optional=True),
    Option("alpha_max", 1.0, "number", low=0.0),
    Option("switch_decay", 0.2, "number", low=0.0, low_open=True),
    Option("reconstruct", False, "bool"),
    Option("background_depth", None, "number", low=0.0, optional=True),
    Option("precision", "float64", choices=("float64", "float32"), core=False),
    Option("preset", None, choices=(None, *PRESETS), core=False),
    Option("rollback", True, "bool"),
    Option("split_spacing", None, "number", low=1.0, low_open=True, optional=True),
    Option("layer_split_spacing", 1.5, "number", low=1.0, low_open=True, optional=True),
    Option("max_particles", None, "int", low=1, optional=True),
    Option("shifting", None, "number", low=0.0, optional=True),
    Option("overlap", None, "number", low=0.0, optional=True),
)
#: Option name -> Option.
BY_NAME = {o.name: o for o in OPTIONS}
NAMES = tuple(BY_NAME)
DEFAULTS = {o.name: o.default for o in OPTIONS}
#: Options whose None a scene file spells as the string "none".
NONE_STRING = tuple(o.name for o in OPTIONS if o.default is not None
                    and (None in o.choices if o.kind == "choice" else o.optional))


#: Particle shifting's coefficient where ``shifting`` is left to its default (the Riemann
#: scheme over a flat bed; docs/scheme.md, finding 13).
SHIFTING = 0.03

#: The overlap relaxation's coefficient where ``overlap`` is left to its default (the
#: Riemann scheme over a bed; docs/coast.md, "Water the swash packs").
OVERLAP = 0.1


def resolve(given: Mapping[str, Any], *, layered: bool, min_depth: float = 0.0,
            bed: bool = False) -> dict:
    """Checks the keyword options ``given`` and fills in the rest.

    The preset sets the knobs whose value equals their default; then the ``"auto"`` rules
    choose the formulation (the Riemann scheme for every scene, with or without layers:
    docs/scheme.md), whether the layers refill by splitting (``layer_split_spacing``: under
    the Riemann scheme, where there are layers), the smoothing length (variable for
    summation, else fixed), the pressure
    gradient (symmetric, which conserves momentum; for the older continuity formulation,
    difference with layers) and the background depth (``None``: the scene's smallest initial
    depth ``min_depth`` for the Riemann scheme, which leaves a lake at rest exactly at rest;
    0 for the other formulations), particle shifting (:data:`SHIFTING` for the Riemann
    scheme over a flat bed, ``bed`` False; none otherwise) and the overlap relaxation
    (:data:`OVERLAP` for the Riemann scheme over a bed; none otherwise).

    Returns
    -------
    dict
        Every option but ``preset``, checked, with no "auto" left and ``alpha_min`` a number:
        the arguments that re-create the run (checkpoints, sweeps).
    """
    unknown = [k for k in given if k not in BY_NAME]
    if unknown:
        raise TypeError(
            f"Simulation() got an unexpected keyword argument {unknown[0]!r}; the options are "
            f"{', '.join(NAMES)}"
        )
    values = dict(DEFAULTS, **given)
    preset = BY_NAME["preset"].check(values.pop("preset"))
    if preset is not None:
        for key, value in PRESETS[preset].items():
            if values[key] == DEFAULTS[key]:
                values[key] = value
    out = {name: BY_NAME[name].check(value) for name, value in values.items()}
    out["threads"] = check_threads(out["threads"])
    if out["alpha_min"] is not None and out["alpha_min"] > out["alpha_max"]:
        raise ValueError(
            f"`alpha_min` ({out['alpha_min']}) must not exceed `alpha_max` ({out['alpha_max']})"
        )
    if out["formulation"] == "auto":
        out["formulation"] = "riemann"
    if out["smoothing_length"] == "auto":
        out["smoothing_length"] = "variable" if out["formulation"] == "summation" else "fixed"
    elif out["smoothing_length"] == "variable" and out["formulation"] != "summation":
        raise ValueError(
            "`smoothing_length='variable'` needs formulation='summation': the "
            f"{out['formulation']} formulation evolves the depth with each particle's h fixed"
        )
    if out["pressure"] == "auto":
        out["pressure"] = ("blended" if out["formulation"] == "riemann"
                           else "difference" if layered and out["formulation"] == "continuity"
                           else "symmetric")
    if out["background_depth"] is None:
        out["background_depth"] = (float(min_depth) if out["formulation"] == "riemann"
                                   and out["pressure"] in ("blended", "symmetric") else 0.0)
    if out["alpha_min"] is None:
        out["alpha_min"] = 0.0
    if out["shifting"] is None:
        out["shifting"] = SHIFTING if out["formulation"] == "riemann" and not bed else 0.0
    elif out["shifting"] > 0 and out["formulation"] != "riemann":
        raise ValueError(
            "`shifting` carries the depth with the Riemann scheme's corrected gradient: it "
            f"needs formulation='riemann', not {out['formulation']!r}; use shifting=0"
        )
    elif out["shifting"] > 0 and bed:
        raise ValueError(
            "`shifting` is not applied over a bed: at a wet-dry edge the particles' "
            "concentration gradient is the edge's, and a shift along it would move the "
            "shoreline; leave it out (0 over a bed)"
        )
    if out["overlap"] is None:
        out["overlap"] = OVERLAP if out["formulation"] == "riemann" and bed else 0.0
    elif out["overlap"] > 0 and out["formulation"] != "riemann":
        raise ValueError(
            "`overlap` relaxes the Riemann scheme's evolved depth: it needs "
            f"formulation='riemann', not {out['formulation']!r}; use overlap=0"
        )
    elif out["overlap"] > 0 and not bed:
        raise ValueError(
            "`overlap` acts over a bed, where the water has free edges that the swash packs "
            "particles against; without one it has nothing to do: leave it out (0 without a "
            "bed), or give the scene a bed (bed=0.0 for flat ground that can dry)"
        )
    if not layered:
        out["layer_split_spacing"] = None  # no layer to refill
    elif "layer_split_spacing" not in given and out["formulation"] != "riemann":
        # The layers refill by splitting under the Riemann scheme only, whose depth is a
        # state the daughters keep (asked for with another formulation, the core refuses it).
        out["layer_split_spacing"] = None
    return out


#: Most worker threads per available core (a thousand threads on two cores made a
#: 17-step run take over 40 s).
THREADS_PER_CORE = 8


def check_threads(threads):
    """``threads`` checked (a whole number >= 1, or None for all cores) and returned; more
    than :data:`THREADS_PER_CORE` per available core is a ValueError."""
    threads = BY_NAME["threads"].check(threads)
    cores = available_cores()
    if threads is not None and threads > THREADS_PER_CORE * cores:
        raise ValueError(
            f"`threads` = {threads} is more than {THREADS_PER_CORE} per core on this "
            f"machine's {cores} core(s); results are bitwise identical for any count, so extra "
            "threads only cost (each spins for work). Leave `threads` out to use all cores"
        )
    return threads


def available_cores() -> int:
    """The cores this process may run on (its affinity where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def core_options(resolved: Mapping[str, Any], gravity: float, dx: float) -> dict:
    """The options dict the compiled core takes: the core's options of ``resolved`` (see
    :func:`resolve`), the scene's gravity and its lattice spacing ``dx`` [m] (particle
    splitting's unit)."""
    out = {o.name: resolved[o.name] for o in OPTIONS if o.core}
    out["gravity"] = gravity
    out["dx"] = dx
    return out


def core_layout(scene) -> dict:
    """What the core needs of ``scene`` besides the particles, as plain (JSON) data: the box,
    each side's kind (a side with a layer is a wall at the layer's outer edge) and the
    absorbing layers. Checkpoints store it, so a run resumes without the scene's functions."""
    layered = scene.layers
    first = next(iter(layered.values()), None)
    specs = scene.layer_specs() if layered else None
    layout = dict(
        box_lo=list(scene.box_lo),
        box_hi=list(scene.box_hi),
        sides=[[s, "wall" if s in layered else scene.boundaries[s]] for s in scene.boundaries],
        layers=specs,
        corners=scene.corners,
        lo=list(scene.lo),
        hi=list(scene.hi),
        split=None if first is None else first.split,
        tangential=None if first is None else first.tangential,
        filter=None if first is None else first.filter,
    )
    if first is not None and first.drift > 0:
        # The low-pass time in seconds: drift_time crossings of the slowest layer.
        layout["drift"] = first.drift
        layout["drift_time"] = first.drift_time * max(s["width"] / s["c"] for s in specs)
    if layered and scene.bed is not None:
        # Over a bed each layer particle relaxes to its own still depth, level - bed.
        layout["level"] = scene.level
    return layout


def core_arguments(layout: Mapping[str, Any], options: Mapping[str, Any], precision: str) -> dict:
    """Keyword arguments of ``CoreSimulation(...)`` and ``CoreSimulation.restore(...)``
    besides the particle state (``position``, ... or ``data``).

    Parameters
    ----------
    layout : dict
        :func:`core_layout` of the scene.
    options : dict
        :func:`core_options`.
    precision : {"float64", "float32"}
    """
    absorbing = None
    if layout["layers"] is not None:
        absorbing = dict(layers=layout["layers"], corners=layout["corners"],
                         lo=list(layout["lo"]), hi=list(layout["hi"]), split=layout["split"],
                         tangential=layout["tangential"],
                         # Absent from checkpoints written before the filter (none then).
                         filter=layout.get("filter"), level=layout.get("level"),
                         # Absent without a drift sink and before it.
                         drift=layout.get("drift"), drift_time=layout.get("drift_time"))
    return dict(
        lo=list(layout["box_lo"]),
        hi=list(layout["box_hi"]),
        sides=[tuple(s) for s in layout["sides"]],
        precision=precision,
        options=dict(options),
        absorbing=absorbing,
    )
