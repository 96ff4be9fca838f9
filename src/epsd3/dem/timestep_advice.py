"""What the time-step advice finds: one :class:`Mode` per contact mode and type pair, and the
:class:`TimestepAdvice` of a scene with its verdict, remedy and table.

The numbers come from :func:`epsd3.dem.stability.advise`, which explains how each mode's
critical time step is derived.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from epsd3.dem.timestep_gran import GranCheck, time_fraction

__all__ = ["MODE_NAMES", "Mode", "TimestepAdvice"]

#: What each mode is called in reports and warnings.
MODE_NAMES = {
    "normal": "normal",
    "tangential": "tangential spring with rotation",
    "rolling": "rolling rocking",
    "torsion": "torsion",
}

#: How to make each mode slower, besides a smaller time step.
_REMEDY = {
    "normal": "make the normal contact softer (lower youngsModulus; k_n ~ Y*)",
    "tangential": "make the contact softer (lower youngsModulus; k_t ~ G* ~ Y) or drop the "
                  "tangential dashpot (tangential_damping off)",
    "rolling": "lower the rolling stiffness (rollingStiffness or coefficientRollingFriction, "
               "k_r ~ k_fac rmu^2)",
    "torsion": "lower the rolling stiffness (rollingStiffness or coefficientRollingFriction, "
               "k_r ~ k_fac rmu^2), or turn torsionTorque off",
}


@dataclass(frozen=True)
class Mode:
    """The most critical contact of one mode and one type pair.

    Attributes
    ----------
    kind : {"normal", "tangential", "rolling", "torsion"}
        See :data:`MODE_NAMES`.
    pair : tuple of int
        ``(type_i, type_j)``; for a wall ``type_j`` is the wall's material type.
    wall : bool
        A particle-wall contact.
    omega : float
        Angular frequency in rad/s (for the coupled tangential mode: of its fastest eigenmode).
    damping_ratio : float
    critical_dt : float
        Largest stable time step in s.
    safe_dt : float
        ``safety * critical_dt`` in s.
    overlap : float
        The overlap it was evaluated at, m.
    source : str
        Where the overlap comes from (actual contacts, an assumed impact, a stated overlap).
    note : str
        What else the number depends on.
    """

    kind: str
    pair: tuple[int, int]
    wall: bool
    omega: float
    damping_ratio: float
    critical_dt: float
    safe_dt: float
    overlap: float
    source: str
    note: str = ""

    @property
    def name(self) -> str:
        """The mode's name, e.g. ``"tangential spring with rotation"``."""
        return MODE_NAMES[self.kind]

    @property
    def where(self) -> str:
        """``"particle type 1 on wall type 1"`` or ``"particle types 1-2"``."""
        a, b = self.pair
        return f"particle type {a} on wall type {b}" if self.wall else f"particle types {a}-{b}"

    @property
    def label(self) -> str:
        """Short type-pair label for tables: ``"1-wall1"`` or ``"1-2"``."""
        a, b = self.pair
        return f"{a}-wall{b}" if self.wall else f"{a}-{b}"


@dataclass(frozen=True)
class TimestepAdvice:
    """Result of :func:`advise`.

    Attributes
    ----------
    dt : float
        The scene's time step in s.
    safety : float
        The safe fraction of each mode's critical time step.
    modes : tuple of Mode
        One per mode and type pair, most critical first.
    assumptions : tuple of str
        What was assumed where the state does not tell (overlaps of type pairs not in contact).
    gran : GranCheck or None
        LIGGGHTS' ``fix check/timestep/gran`` fractions on the same state, when a registry
        was given.
    lists : str or None
        Why the neighbor settings may miss contacts between two builds at the state's speeds
        (:meth:`NeighborSettings.stale_lists <epsd3.dem.neighbors.NeighborSettings.stale_lists>`),
        or None; given with ``gran``.
    """

    dt: float
    safety: float
    modes: tuple[Mode, ...]
    assumptions: tuple[str, ...] = ()
    gran: GranCheck | None = None
    lists: str | None = None

    @property
    def binding(self) -> Mode | None:
        """The mode with the smallest critical time step (None without contacts)."""
        return self.modes[0] if self.modes else None

    @property
    def critical_dt(self) -> float:
        """The binding mode's critical time step in s (inf without contacts)."""
        return self.modes[0].critical_dt if self.modes else math.inf

    @property
    def safe_dt(self) -> float:
        """The largest safe time step, ``safety * critical_dt``, in s."""
        return self.safety * self.critical_dt

    @property
    def fraction(self) -> float:
        """``dt / critical_dt`` (infinite when the critical time step is 0)."""
        return time_fraction(self.dt, self.critical_dt)

    @property
    def ok(self) -> bool:
        """``dt <= safe_dt``."""
        return self.dt <= self.safe_dt

    def message(self) -> str:
        """The verdict in one sentence, with the remedy when the step is unsafe."""
        m = self.binding
        if m is None:
            return f"dt = {self.dt:.4g} s: no contact can form, no contact mode limits it"
        if m.critical_dt == 0:
            stiff = [x for x in self.modes if x.critical_dt == 0]
            names = sorted({f"{x.name} ({x.where})" for x in stiff})
            remedies = sorted({_REMEDY[x.kind] for x in stiff})
            return (f"dt = {self.dt:.4g} s: the {' and the '.join(names)} mode"
                    f"{'s have' if len(names) > 1 else ' has'} a stiffness or damping beyond "
                    "the float64 range, so no time step is stable: "
                    f"{'; or '.join(remedies)}")
        head = (f"dt = {self.dt:.4g} s is {self.fraction:.3g} of the critical time step "
                f"{m.critical_dt:.4g} s of the {m.name} mode ({m.where}, damping ratio "
                f"{m.damping_ratio:.3g})")
        if self.ok:
            return (f"{head}; the largest safe dt ({self.safety:g} of it) is "
                    f"{self.safe_dt:.4g} s: OK")
        return (f"{head}, above the safe fraction {self.safety:g}: the largest safe time step is "
                f"{self.safe_dt:.4g} s. Reduce the time step to at most {self.safe_dt:.4g} s "
                f"(LIGGGHTS: timestep {self.safe_dt:.3g}), or {_REMEDY[m.kind]}")

    def render(self) -> str:
        """A table of the modes, the verdict, LIGGGHTS' fractions and the assumptions."""
        out = [f"Timestep advice (dt = {self.dt:.4g} s, safe fraction {self.safety:g} of each "
               "mode's critical time step):"]
        if self.modes:
            heads = ["mode", "type pair", "omega [rad/s]", "zeta", "critical dt [s]",
                     "safe dt [s]", "dt/critical", "overlap [m]", "overlap from"]
            rows = [heads] + [[m.name, m.label, f"{m.omega:.4g}",
                               f"{m.damping_ratio:.3g}" if math.isfinite(m.damping_ratio) else "-",
                               f"{m.critical_dt:.4g}", f"{m.safe_dt:.4g}",
                               f"{time_fraction(self.dt, m.critical_dt):.3g}", f"{m.overlap:.3g}",
                               m.source]
                              for m in self.modes]
            widths = [max(len(r[k]) for r in rows) for k in range(len(heads))]
            out += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
                    for r in rows]
            out += [f"  note ({m.name}, {m.label}): {m.note}" for m in self.modes if m.note]
        out.append(f"  {'verdict' if self.ok else 'WARNING'}: {self.message()}")
        if self.gran is not None:
            out.append("  " + self.gran.render())
        if self.lists is not None:
            out.append(f"  WARNING: {self.lists}")
        out += [f"  assumed: {a}" for a in self.assumptions]
        return "\n".join(out) + "\n"
