"""Small scenes written twice: as a LIGGGHTS 3.8.0 input script and as an epsd3 Simulation.

One dictionary describes a scene (the golden cases of :mod:`epsd3.testing.reference_case` store
theirs): spheres (or discs) under ``particles``, an optional primitive plane at height ``wall``
(a ``zplane``, a ``yplane`` in 2D), ``gravity`` (9.81 m/s^2 down), the contact model
(``normal``, ``rolling``, the switches ``torsion``, ``limit_force``, ``tangential_damping``)
and the property tables per type (``Y`` in Pa, ``nu``) and per type pair (``e``, ``mu``,
``rmu``, ``eta_r``), the scalars ``k_fac`` (``rollingStiffness``) and ``v_char`` (m/s, Hooke),
``dt`` (s), ``steps``, ``skin`` (m) and ``dimension``. :func:`liggghts_script` renders the
input script (a ``dump custom`` of every step with ``%.17g`` into ``dump.out``),
:func:`simulation` builds the same scene in epsd3.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from epsd3.dem.fixes import Enforce2D, Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.material.properties import PropertyRegistry

__all__ = ["DUMP_COLUMNS", "liggghts_script", "property_lines", "simulation"]

#: The per-atom columns the script dumps after ``id``, in order.
DUMP_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "fx", "fy", "fz",
                "tqx", "tqy", "tqz")


def _matrix(values: list[list[float]]) -> str:
    return f"{len(values)} " + " ".join(repr(float(v)) for row in values for v in row)


def property_lines(s: dict[str, Any]) -> list[str]:
    """The ``fix property/global`` lines of scene ``s``."""
    lines = [
        "fix m1 all property/global youngsModulus peratomtype "
        + " ".join(repr(float(v)) for v in s["Y"]),
        "fix m2 all property/global poissonsRatio peratomtype "
        + " ".join(repr(float(v)) for v in s["nu"]),
        f"fix m3 all property/global coefficientRestitution peratomtypepair {_matrix(s['e'])}",
        f"fix m4 all property/global coefficientFriction peratomtypepair {_matrix(s['mu'])}",
        f"fix m5 all property/global coefficientRollingFriction peratomtypepair "
        f"{_matrix(s['rmu'])}",
        f"fix m6 all property/global coefficientRollingViscousDamping peratomtypepair "
        f"{_matrix(s['eta_r'])}",
        f"fix m7 all property/global rollingStiffness scalar {s['k_fac']!r}",
    ]
    if s["normal"] == "hooke":
        lines.append(f"fix m8 all property/global characteristicVelocity scalar {s['v_char']!r}")
    return lines


def _model_words(s: dict[str, Any]) -> tuple[str, str]:
    """The model keywords and their options (a wall wants the options after its plane)."""
    options = ""
    if s.get("limit_force"):
        options += " limitForce on"
    if not s.get("tangential_damping", True):
        options += " tangential_damping off"
    if s.get("torsion"):
        options += " torsionTorque on"
    rolling = s.get("rolling", "epsd3")
    return f"model {s['normal']} tangential history rolling_friction {rolling}", options


def liggghts_script(s: dict[str, Any]) -> str:
    """The LIGGGHTS input script of scene ``s`` (its dump file is ``dump.out``)."""
    two_d = s.get("dimension", 3) == 2
    models, options = _model_words(s)
    ntypes = len(s["Y"])
    out = ["atom_style granular", "atom_modify map array",
           "boundary f f p" if two_d else "boundary f f f", "newton off",
           "communicate single vel yes", "units si"]
    if two_d:
        out.append("dimension 2")
    out += ["region domain block -0.2 0.2 -0.2 0.2 " + ("-0.01 0.01" if two_d else "-0.2 0.2")
            + " units box", f"create_box {ntypes} domain", f"neighbor {s['skin']!r} bin",
            "neigh_modify delay 0", *property_lines(s),
            f"pair_style gran {models}{options}", "pair_coeff * *",
            f"timestep {s['dt']!r}"]
    if s.get("gravity"):
        out.append("fix gravi all gravity 9.81 vector " + ("0.0 -1.0 0.0" if two_d
                                                           else "0.0 0.0 -1.0"))
    if s.get("wall") is not None:
        plane = "yplane" if two_d else "zplane"
        out.append(f"fix wall all wall/gran {models} primitive type 1 {plane} "
                   f"{s['wall']!r}{options}")
    for k, q in enumerate(s["particles"], start=1):
        x = " ".join(repr(float(c)) for c in q["x"])
        out.append(f"create_atoms {q['type']} single {x} units box")
        vel = " ".join(f"{n} {float(c)!r}" for n, c in zip(("vx", "vy", "vz"), q["v"], strict=True))
        om = " ".join(f"{n} {float(c)!r}" for n, c in zip(("omegax", "omegay", "omegaz"),
                                                        q["omega"], strict=True))
        out.append(f"set atom {k} diameter {2 * q['radius']!r} density {q['density']!r} "
                   f"{vel} {om}")
    out.append("fix integr all nve/sphere")
    if two_d:
        out.append("fix e2d all enforce2d")
    out += ["dump d all custom 1 dump.out id " + " ".join(DUMP_COLUMNS),
            "dump_modify d sort id format \"%d" + " %.17g" * len(DUMP_COLUMNS) + "\"",
            "thermo 1000", f"run {s['steps']}"]
    return "\n".join(out) + "\n"


def simulation(s: dict[str, Any]) -> Simulation:
    """The epsd3 twin of scene ``s``, ready to run ``s["steps"]`` steps."""
    dim = s.get("dimension", 3)
    reg = PropertyRegistry.from_liggghts(f"create_box {len(s['Y'])} domain\n"
                                         + "\n".join(property_lines(s)))
    ps = s["particles"]
    p = Particles.spheres(np.array([q["x"] for q in ps], float).T, [q["radius"] for q in ps],
                          density=[q["density"] for q in ps],
                          v=np.array([q["v"] for q in ps], float).T,
                          omega=np.array([q["omega"] for q in ps], float).T,
                          type=[q["type"] for q in ps], dimension=dim)
    fixes: list = []
    if s.get("gravity"):
        fixes.append(Gravity.liggghts(9.81, (0.0, -1.0, 0.0) if dim == 2 else (0.0, 0.0, -1.0)))
    if s.get("wall") is not None:
        fixes.append(PlaneWall("yplane" if dim == 2 else "zplane", s["wall"]))
    if dim == 2:
        fixes.append(Enforce2D())
    model = ContactModel(s["normal"], "history", s.get("rolling", "epsd3"),
                         torsion_torque=bool(s.get("torsion")),
                         tangential_damping=s.get("tangential_damping", True),
                         limit_force=bool(s.get("limit_force")))
    return Simulation(p, reg, model, dt=s["dt"], fixes=fixes, dimension=dim,
                      neighbor=NeighborSettings(skin=s["skin"]))
