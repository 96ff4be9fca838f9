"""Small scenes written twice: as a LIGGGHTS 3.8.0 input script and as an epsd3 Simulation.

One parameter dictionary describes a scene: spheres (or discs), an optional primitive
plane, gravity, the contact model and the property tables. :func:`liggghts_script`
renders the input script (a ``dump custom`` of every step with ``%.17g``),
:func:`run_liggghts` runs it and parses the dump, :func:`simulation` builds the same scene
in epsd3. Used by the live differential tests and by ``tests/make_golden.py``.
"""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import numpy as np

from epsd3.dem.fixes import Enforce2D, Gravity
from epsd3.dem.model import ContactModel
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import PlaneWall
from epsd3.liggghts.dump_read import read_dump_text
from epsd3.material.properties import PropertyRegistry

COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "fx", "fy", "fz",
           "tqx", "tqy", "tqz")


def _matrix(values: list[list[float]]) -> str:
    return f"{len(values)} " + " ".join(repr(float(v)) for row in values for v in row)


def property_lines(s: dict) -> list[str]:
    """The ``fix property/global`` lines of a scene."""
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


def _model_words(s: dict) -> tuple[str, str]:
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


def liggghts_script(s: dict) -> str:
    """The LIGGGHTS input script of scene ``s`` (dump file ``dump.out``)."""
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
    out += ["dump d all custom 1 dump.out id " + " ".join(COLUMNS),
            "dump_modify d sort id format \"%d" + " %.17g" * len(COLUMNS) + "\"",
            "thermo 1000", f"run {s['steps']}"]
    return "\n".join(out) + "\n"


def parse_dump(text: str) -> tuple[np.ndarray, np.ndarray]:
    """Steps (k,) and per-step rows (k, n, columns after id) of a ``dump custom`` of ``id``
    and other columns (:data:`COLUMNS` in the scenes' dumps)."""
    frames = read_dump_text(text)
    return (np.array([f.step for f in frames]),
            np.array([f.table(list(f.columns)[1:]) for f in frames]))


def run_liggghts(s: dict, liggghts: str, *, timeout: float = 120) -> tuple[np.ndarray, np.ndarray]:
    """Run scene ``s`` with the LIGGGHTS binary; returns :func:`parse_dump` of its dump."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.scene").write_text(liggghts_script(s))
        done = subprocess.run([liggghts, "-in", "in.scene", "-log", "none", "-echo", "none"],
                              cwd=tmp, capture_output=True, text=True, timeout=timeout)
        if done.returncode != 0 or "ERROR" in done.stdout:
            raise RuntimeError(f"liggghts failed:\n{done.stdout[-2000:]}")
        return parse_dump((Path(tmp) / "dump.out").read_text())


def simulation(s: dict) -> Simulation:
    """The epsd3 twin of scene ``s``."""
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


def run_epsd3(s: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run the epsd3 twin; same layout as :func:`run_liggghts`."""
    traj = simulation(s).run(s["steps"])
    frames = np.concatenate([traj.x, traj.v, traj.omega, traj.force, traj.torque], axis=1)
    return traj.step, frames.transpose(0, 2, 1)


def deviation(ref: np.ndarray, got: np.ndarray) -> float:
    """Max |got - ref| over all steps, scaled by each column's max |ref| (per particle)."""
    scale = np.abs(ref).max(axis=0, keepdims=True)
    scale[scale == 0] = 1.0
    return float((np.abs(got - ref) / scale).max())


def sphere_on_plane(*, v=(0.3, 0.1, 0.0), omega=(1.0, 20.0, 3.0), rmu=0.1, eta_r=0.3, mu=0.5,
                    e=0.5, Y=1e7, k_fac=2.25, normal="hertz", torsion=False, steps=600,
                    dt=1e-5, dimension=3, height=0.00999, **extra) -> dict:
    """One sphere (R 10 mm) with its centre at ``height`` above a plane (resting on it by
    default), with the given initial motion."""
    r, rho = 0.01, 2500.0
    if dimension == 2:
        x = (0.0, height, 0.0)
        v, omega = (v[0], 0.0, 0.0), (0.0, 0.0, omega[2])
    else:
        x = (0.0, 0.0, height)
    s = {"Y": [Y], "nu": [0.3], "e": [[e]], "mu": [[mu]], "rmu": [[rmu]], "eta_r": [[eta_r]],
         "k_fac": k_fac, "normal": normal, "v_char": 0.5, "torsion": torsion, "dt": dt,
         "steps": steps, "skin": 0.002, "gravity": True, "wall": 0.0, "dimension": dimension,
         "particles": [{"type": 1, "radius": r, "density": rho, "x": x, "v": v,
                        "omega": omega}]}
    s.update(extra)
    return s


#: Centre height (m) of the sphere of :func:`sphere_on_plane` at rest on the plane under gravity:
#: the equilibrium overlap of the reference run ``rest_kick_small`` (validation/kick.py).
REST_HEIGHT = 0.009973008924843728


def kicked_sphere(*, omega=(0.0, 0.02, 0.0), **extra) -> dict:
    """The sphere of :func:`sphere_on_plane` at rest in its equilibrium overlap, kicked into
    rocking by a small spin (the reference run ``rest_kick_small``)."""
    return sphere_on_plane(v=(0.0, 0.0, 0.0), omega=omega, height=REST_HEIGHT, **extra)


def pair_on_plane(*, steps=600, dimension=3, **extra) -> dict:
    """Two types: a sphere resting on the plane and a smaller one resting on it, off-centre."""
    if dimension == 2:
        xs = [(0.0, 0.00999, 0.0), (0.003, 0.0278, 0.0)]
        vs, oms = [(0.05, 0.0, 0.0), (0.0, 0.0, 0.0)], [(0.0, 0.0, -2.0), (0.0, 0.0, 3.0)]
    else:
        xs = [(0.0, 0.0, 0.00999), (0.002, 0.001, 0.0277)]
        vs, oms = [(0.05, 0.0, 0.0), (0.0, 0.01, 0.0)], [(0.0, -2.0, 1.0), (3.0, 0.0, 4.0)]
    s = {"Y": [1e7, 2e7], "nu": [0.3, 0.25], "e": [[0.5, 0.6], [0.6, 0.7]],
         "mu": [[0.5, 0.4], [0.4, 0.3]], "rmu": [[0.1, 0.3], [0.3, 0.2]],
         "eta_r": [[0.3, 0.5], [0.5, 0.2]], "k_fac": 3.0, "normal": "hertz", "v_char": 0.5,
         "dt": 1e-5, "steps": steps, "skin": 0.002, "gravity": True, "wall": 0.0,
         "dimension": dimension,
         "particles": [{"type": 1, "radius": 0.01, "density": 2500.0, "x": xs[0], "v": vs[0],
                        "omega": oms[0]},
                       {"type": 2, "radius": 0.008, "density": 3000.0, "x": xs[1], "v": vs[1],
                        "omega": oms[1]}]}
    s.update(extra)
    return s
