"""Small scenes written twice: as a LIGGGHTS 3.8.0 input script and as an epsd3 Simulation.

One parameter dictionary describes a scene (:mod:`epsd3.testing.scene_spec`, which renders
it as a script, :func:`liggghts_script`, and builds it in epsd3, :func:`simulation`): the
functions below make the dictionaries of the tests, :func:`run_liggghts` runs a scene with the
binary and parses the dump. Used by the live differential tests and by
``tests/make_golden.py``.
"""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import numpy as np

from epsd3.liggghts.dump_read import read_dump_text
from epsd3.testing.scene_spec import DUMP_COLUMNS as COLUMNS
from epsd3.testing.scene_spec import liggghts_script, property_lines, simulation

__all__ = ["COLUMNS", "deviation", "kicked_sphere", "liggghts_script", "pair_on_plane",
           "parse_dump", "property_lines", "run_epsd3", "run_liggghts", "simulation",
           "sphere_on_plane"]


def parse_dump(text: str) -> tuple[np.ndarray, np.ndarray]:
    """Steps (k,) and per-step rows (k, n, m) of a ``dump custom`` of ``id`` and m more columns
    (:data:`COLUMNS` for the scenes' dumps), as float64."""
    frames = read_dump_text(text)
    return (np.array([f.step for f in frames]),
            np.array([np.stack([np.asarray(v, dtype=np.float64)
                                for v in list(f.columns.values())[1:]], axis=1)
                      for f in frames]))


def liggghts_version(liggghts: str) -> str:
    """The version line of the binary's ``-h`` banner (stored beside generated outputs)."""
    banner = subprocess.run([liggghts, "-h"], capture_output=True, text=True).stdout
    return next((line for line in banner.splitlines() if "LIGGGHTS" in line), "LIGGGHTS")


def run_liggghts(s: dict, liggghts: str, *, timeout: float = 120) -> tuple[np.ndarray, np.ndarray]:
    """Run scene ``s`` with the LIGGGHTS binary; returns :func:`parse_dump` of its dump."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.scene").write_text(liggghts_script(s))
        done = subprocess.run([liggghts, "-in", "in.scene", "-log", "none", "-echo", "none"],
                              cwd=tmp, capture_output=True, text=True, timeout=timeout)
        if done.returncode != 0 or "ERROR" in done.stdout:
            raise RuntimeError(f"liggghts failed:\n{done.stdout[-2000:]}")
        return parse_dump((Path(tmp) / "dump.out").read_text())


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
