"""The rolling models side by side: the same scenes under each model and option.

Each :class:`Variant` is a label and a :class:`~epsd3.dem.model.ContactModel`; :func:`compare`
runs the three scenes of the comparison for each variant and returns one :class:`Outcome` per
variant, :func:`markdown` tabulates them. The scenes:

- **rolling to rest** (:func:`rolling_stop`): the sphere of :func:`~epsd3.analysis.scenes.
  rolling_sphere` rolling at ``v0`` without slip; its stopping distance against the rigid-body
  value ``0.7 v0^2 / (rmu g)`` of a constant rolling torque ``rmu R m g``, and how much of
  the energy the rolling law dissipated went through its dashpot (the energy ledger,
  :mod:`epsd3.dem.energy`; the rest is slip at full mobilisation);
- **kicked at rest** (:func:`rest_oscillation`): the same sphere at rest, given ``omega_y =
  kick``; how large its rocking is over the last third of the run (a spring-dashpot model
  decays, a model without a spring reverses its torque every step and chatters);
- **pile** (:func:`pile`): the 400 spheres of :func:`~epsd3.analysis.scenes.box_pile` settled
  in the box (bed height, and the rolling law's share of the energy dissipated while
  settling), then the box opened on one side (the wall at ``x = 35 mm`` left
  out, the settled spheres at rest, contact histories starting anew) and the heap's height,
  slope angle and run-out after the collapse (:func:`~epsd3.analysis.measure.heap`).

The variants share one material (:func:`~epsd3.analysis.scenes.material`, which holds every
table the registered rolling models read), so the differences are the models'.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from epsd3.analysis import measure
from epsd3.analysis.scenes import G, box_pile, rolling_sphere, run_until_stopped
from epsd3.dem.energy import EnergyLedger
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.errors import InputError
from epsd3.laws.registry import keywords

__all__ = [
    "OPTION_VARIANTS",
    "SCENES",
    "Outcome",
    "Variant",
    "compare",
    "comparison_variants",
    "default_variants",
    "markdown",
    "pile",
    "rest_oscillation",
    "rolling_stop",
]

#: The scenes :func:`compare` can run, in table order.
SCENES = ("rolling", "kick", "pile")


@dataclass(frozen=True)
class Variant:
    """One column of the comparison: a label and the contact model of every contact.

    Attributes
    ----------
    label : str
        As the table shows it (``"epsd3"``, ``"epsd3 + capped damping"``).
    model : ContactModel
        Pairs and walls alike.
    """

    label: str
    model: ContactModel


def default_variants() -> tuple[Variant, ...]:
    """Every registered rolling model with LIGGGHTS' defaults, in registration order."""
    return tuple(Variant(k, ContactModel(rolling=k)) for k in keywords("rolling"))


#: The epsd3 options of :func:`comparison_variants`, by label (keywords of ``ContactModel``).
OPTION_VARIANTS: dict[str, dict[str, bool | float]] = {
    "epsd3 + capped damping": {"capped_rolling_damping": True},
    "epsd3 + objective histories": {"objective_rolling_history": True,
                                    "objective_tangential_history": True},
    "epsd3 + all options": {"objective_rolling_history": True,
                            "objective_tangential_history": True,
                            "capped_rolling_damping": True, "capped_tangential_damping": True},
}


def comparison_variants() -> tuple[Variant, ...]:
    """The variants of the docs table: :func:`default_variants`, then epsd3 with the options
    of :data:`OPTION_VARIANTS` (every option off is LIGGGHTS' epsd3)."""
    return (*default_variants(),
            *(Variant(label, ContactModel(rolling="epsd3", **options))
              for label, options in OPTION_VARIANTS.items()))


@dataclass(frozen=True)
class Outcome:
    """What the scenes measured for one variant (NaN for a scene not run).

    Attributes
    ----------
    label : str
    stop_distance : float
        Rolling to rest: distance in m to the first stop.
    stop_ratio : float
        ``stop_distance / (0.7 v0^2 / (rmu g))``.
    stop_dashpot_share : float
        Rolling to rest: energy the rolling dashpot dissipated over all the rolling law
        dissipated (dashpot and slip, from the energy ledger, :mod:`epsd3.dem.energy`), up to
        the stop; the rest is rolling slip at full mobilisation.
    rest_omega : float
        Kicked at rest: largest ``|omega_y|`` in rad/s over the last third of the run.
    rest_rotation : float
        Kicked at rest: largest ``|theta_y|`` in rad over the run (the rocking amplitude).
    bed_height : float
        Pile: settled bed height in m (:func:`~epsd3.analysis.measure.bed_statistics`).
    bed_rolling_share : float
        Pile: energy the rolling law dissipated while the pile settled over all the energy
        dissipated then.
    heap_height : float
        Pile: height of the collapsed heap in m.
    heap_angle : float
        Pile: slope of the collapsed heap in degrees.
    heap_runout : float
        Pile: run-out of the collapsed heap in m.
    """

    label: str
    stop_distance: float = math.nan
    stop_ratio: float = math.nan
    stop_dashpot_share: float = math.nan
    rest_omega: float = math.nan
    rest_rotation: float = math.nan
    bed_height: float = math.nan
    bed_rolling_share: float = math.nan
    heap_height: float = math.nan
    heap_angle: float = math.nan
    heap_runout: float = math.nan


def rolling_stop(model: ContactModel, *, v0: float = 0.5, rmu: float = 0.1, dt: float = 1e-5,
                 max_time: float = 2.0) -> tuple[float, float, float]:
    """Stopping distance of the rolling sphere under ``model``.

    Parameters
    ----------
    model : ContactModel
    v0 : float
        Initial speed in m/s (rolling without slip).
    rmu : float
        Coefficient of rolling friction.
    dt : float
        Time step in s.
    max_time : float
        Simulated time limit in s.

    Returns
    -------
    distance : float
        In m.
    ratio : float
        ``distance / (0.7 v0^2 / (rmu g))``.
    dashpot_share : float
        Energy the rolling dashpot dissipated over all the rolling law dissipated (dashpot
        and slip), up to the stop.

    Raises
    ------
    InputError
        If the sphere has not stopped after ``max_time``.
    """
    sim = rolling_sphere(v0=v0, rmu=rmu, dt=dt, model=model, energy=True)
    stop = measure.stopping(run_until_stopped(sim, max_time=max_time, record_every=100,
                                              guard=False))
    if stop is None:
        raise InputError(f"the sphere under {model} has not stopped after {max_time} s; "
                         "raise `max_time`")
    return (stop.distance, stop.distance / (0.7 * v0 * v0 / (rmu * G)),
            _dashpot_share(sim.energy))


def rest_oscillation(model: ContactModel, *, kick: float = 0.02, duration: float = 0.3,
                     dt: float = 1e-5) -> tuple[float, float]:
    """Rocking of the sphere at rest after an angular kick, under ``model``.

    Parameters
    ----------
    model : ContactModel
    kick : float
        Initial ``omega_y`` in rad/s (the sphere's centre at rest).
    duration : float
        Simulated time in s.
    dt : float
        Time step in s.

    Returns
    -------
    rest_omega : float
        Largest ``|omega_y|`` in rad/s over the last third of the run.
    rotation : float
        Largest ``|theta_y|`` in rad over the run (``omega_y`` integrated step by step).
    """
    sim = rolling_sphere(v0=0.0, omega=kick, dt=dt, model=model)
    steps = max(3, math.ceil(duration / dt - 1e-9))
    traj = sim.run(steps, guard=False)
    omega = traj.omega[:, 1, 0]
    theta = np.cumsum(omega[1:]) * dt
    return float(np.abs(omega[-(steps // 3):]).max()), float(np.abs(theta).max())


def pile(model: ContactModel, *, layers: int = 16, settle: float = 0.4,
         collapse: float = 0.4, dt: float = 1e-5, seed: int = 10007
         ) -> tuple[float, float, measure.Heap]:
    """Bed height of the settled box pile and the heap it collapses into, under ``model``.

    Parameters
    ----------
    model : ContactModel
    layers : int
        Lattice layers of 25 spheres (:func:`~epsd3.analysis.scenes.box_pile`).
    settle, collapse : float
        Simulated time in s of the settling in the closed box and of the collapse.
    dt : float
        Time step in s.
    seed : int
        Of the packing.

    Returns
    -------
    bed_height : float
        In m.
    rolling_share : float
        Energy the rolling law dissipated while the pile settled over all it dissipated.
    heap : Heap
    """
    sim = box_pile(model=model, layers=layers, seed=seed, dt=dt, energy=True)
    sim.run(math.ceil(settle / dt - 1e-9), record_every=10**9, guard=False)
    p = sim.particles
    area = 0.035 * 0.035
    bed = measure.bed_statistics(p.x, p.radius, area=area, top=min(25, p.n)).height
    settled = Particles.spheres(p.x.copy(), p.radius.copy(), mass=p.mass.copy())
    opened = box_pile(model=model, state=settled, open_side=True, dt=dt)
    opened.run(math.ceil(collapse / dt - 1e-9), record_every=10**9, guard=False)
    return (bed, _rolling_share(sim.energy),
            measure.heap(opened.particles.x, opened.particles.radius))


def _dashpot_share(ledger: EnergyLedger) -> float:
    """Rolling dashpot over rolling dashpot plus rolling slip (0 when both are 0)."""
    dashpot = ledger.value("rolling_dashpot")
    rolling = dashpot + ledger.value("rolling_slip")
    return dashpot / rolling if rolling > 0.0 else 0.0


def _rolling_share(ledger: EnergyLedger) -> float:
    """Rolling dashpot plus rolling slip over all the energy the ledger booked as dissipated
    (0 when nothing was dissipated)."""
    rolling = ledger.value("rolling_dashpot") + ledger.value("rolling_slip")
    total = ledger.value("dissipated")
    return rolling / total if total > 0.0 else 0.0


def compare(variants: Sequence[Variant] | None = None, *,
            scenes: Sequence[str] = SCENES, dt: float = 1e-5, layers: int = 16,
            pile_dt: float = 1e-5, settle: float = 0.4, collapse: float = 0.4,
            progress: Callable[[str], None] | None = None) -> list[Outcome]:
    """Run ``scenes`` for each variant.

    Parameters
    ----------
    variants : sequence of Variant, optional
        Default :func:`default_variants`.
    scenes : sequence of str
        A subset of :data:`SCENES`.
    dt : float
        Time step of the sphere scenes in s.
    layers : int
        Size of the pile (25 spheres a layer).
    pile_dt, settle, collapse : float
        Time step of the pile, and the simulated times of its settling and its collapse, in
        s (:func:`pile`). The pile's spheres are 2-3 mm and softer (Y = 5 MPa): its critical
        step is about a third of the rolling sphere's.
    progress : callable, optional
        Called with ``"label: scene"`` before each run.

    Returns
    -------
    list of Outcome
        One per variant, in order.
    """
    unknown = sorted(set(scenes) - set(SCENES))
    if unknown:
        raise InputError(f"`scenes` must be among {SCENES}, got {unknown}")
    rows = []
    for variant in default_variants() if variants is None else variants:
        got: dict[str, float] = {}
        for scene in scenes:
            if progress is not None:
                progress(f"{variant.label}: {scene}")
            if scene == "rolling":
                (got["stop_distance"], got["stop_ratio"],
                 got["stop_dashpot_share"]) = rolling_stop(variant.model, dt=dt)
            elif scene == "kick":
                got["rest_omega"], got["rest_rotation"] = rest_oscillation(variant.model, dt=dt)
            else:
                got["bed_height"], got["bed_rolling_share"], h = pile(
                    variant.model, layers=layers, dt=pile_dt, settle=settle, collapse=collapse)
                got.update(heap_height=h.height, heap_angle=h.angle, heap_runout=h.runout)
        rows.append(Outcome(variant.label, **got))
    return rows


#: Column header and format of each :class:`Outcome` field in :func:`markdown` (SI units
#: shown as mm, degrees and rad/s).
_COLUMNS = {
    "stop_distance": ("stop (mm)", lambda v: f"{v * 1e3:.2f}"),
    "stop_ratio": ("stop / 0.7 v0²/(rmu g)", lambda v: f"{v:.4f}"),
    "stop_dashpot_share": ("rolling dashpot / rolling loss, stop", lambda v: f"{v:.2%}"),
    "rest_omega": ("rest \\|ω\\| (rad/s)", lambda v: f"{v:.3g}"),
    "rest_rotation": ("rocking \\|θ\\| (rad)", lambda v: f"{v:.3g}"),
    "bed_height": ("bed height (mm)", lambda v: f"{v * 1e3:.2f}"),
    "bed_rolling_share": ("rolling / all dissipation, settling", lambda v: f"{v:.1%}"),
    "heap_height": ("heap height (mm)", lambda v: f"{v * 1e3:.2f}"),
    "heap_angle": ("heap angle (°)", lambda v: f"{v:.1f}"),
    "heap_runout": ("run-out (mm)", lambda v: f"{v * 1e3:.1f}"),
}


def markdown(rows: Sequence[Outcome]) -> str:
    """The outcomes as a Markdown table, one row per variant; columns of scenes not run are
    left out."""
    names = [f.name for f in fields(Outcome)[1:]
             if any(not math.isnan(getattr(r, f.name)) for r in rows)]
    head = ["model", *(_COLUMNS[n][0] for n in names)]
    lines = ["| " + " | ".join(head) + " |", "|---" + "|---:" * len(names) + "|"]
    for r in rows:
        cells = [_COLUMNS[n][1](getattr(r, n)) for n in names]
        lines.append("| " + " | ".join([r.label, *cells]) + " |")
    return "\n".join(lines) + "\n"
