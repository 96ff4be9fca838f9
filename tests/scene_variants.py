"""Variants of the scenes of ``liggghts_scenes`` that its renderer cannot express.

Three keys on top of a ``liggghts_scenes`` scene dictionary, each rendered twice (LIGGGHTS
input script and epsd3 :class:`~epsd3.dem.simulation.Simulation`):

``tangential``
    ``"history"`` (default) or ``"no_history"``. LIGGGHTS' ``no_history`` is a viscous
    tangential force ``-gamma v_tr``; epsd3 has no such law, so the twin uses
    ``ContactModel(tangential=None)`` and a variant must keep ``v_tr`` exactly zero (the
    LIGGGHTS force is then ``-0.0``, and both agree bit for bit).
``integrate``
    1-based atom ids of the ``fix nve/sphere`` group (default: all atoms).
``shear``
    ``(axis letter, velocity in m/s)`` of the wall, LIGGGHTS ``shear x 0.1``.

Golden files of variants live in ``tests/data/variants`` (not ``tests/data/golden``, whose
test renders scenes with ``liggghts_scenes`` alone). :func:`regenerate` writes them.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

import liggghts_scenes as scenes
from epsd3.dem.neighbors import NeighborSettings
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import AXES, PlaneWall
from epsd3.material.properties import PropertyRegistry

GOLDEN = Path(__file__).parent / "data" / "variants"
LIGGGHTS = shutil.which("liggghts")


def liggghts_script(s: dict) -> str:
    """The LIGGGHTS input script of variant ``s`` (``liggghts_scenes`` plus the three keys)."""
    text = scenes.liggghts_script(s)
    tangential = s.get("tangential", "history")
    text = text.replace(" tangential history ", f" tangential {tangential} ")
    if s.get("shear") is not None:
        axis, velocity = s["shear"]
        plane = "yplane" if s.get("dimension", 3) == 2 else "zplane"
        wall = f" primitive type 1 {plane} {s['wall']!r}"
        assert wall in text
        text = text.replace(wall, f"{wall} shear {axis} {float(velocity)!r}")
    if s.get("integrate") is not None:
        ids = " ".join(str(k) for k in s["integrate"])
        text = text.replace("fix integr all nve/sphere",
                            f"group mobile id {ids}\nfix integr mobile nve/sphere")
    return text


def simulation(s: dict) -> Simulation:
    """The epsd3 twin of variant ``s``."""
    base = scenes.simulation(s)
    reg = PropertyRegistry.from_liggghts(f"create_box {len(s['Y'])} domain\n"
                                         + "\n".join(scenes.property_lines(s)))
    model = base.model
    if s.get("tangential", "history") == "no_history":
        model = replace(model, tangential=None)
    fixes = list(base.fixes)
    if s.get("shear") is not None:
        axis, velocity = s["shear"]
        fixes = [replace(f, shear=(AXES[f"{axis}plane"], float(velocity)))
                 if isinstance(f, PlaneWall) else f for f in fixes]
    group = None if s.get("integrate") is None else [k - 1 for k in s["integrate"]]
    return Simulation(base.particles, reg, model, dt=s["dt"], fixes=fixes, integrate=group,
                      dimension=base.dimension, neighbor=NeighborSettings(skin=s["skin"]))


def run_epsd3(s: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run the epsd3 twin: steps (k,) and rows (k, n, 15) of :data:`liggghts_scenes.COLUMNS`."""
    traj = simulation(s).run(s["steps"])
    frames = np.concatenate([traj.x, traj.v, traj.omega, traj.force, traj.torque], axis=1)
    return traj.step, frames.transpose(0, 2, 1)


def run_liggghts(s: dict, liggghts: str, *, timeout: float = 120) -> tuple[np.ndarray,
                                                                            np.ndarray]:
    """Run variant ``s`` with the LIGGGHTS binary; same layout as :func:`run_epsd3`."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.scene").write_text(liggghts_script(s))
        done = subprocess.run([liggghts, "-in", "in.scene", "-log", "none", "-echo", "none"],
                              cwd=tmp, capture_output=True, text=True, timeout=timeout)
        if done.returncode != 0 or "ERROR" in done.stdout:
            raise RuntimeError(f"liggghts failed:\n{done.stdout[-2000:]}")
        return scenes.parse_dump((Path(tmp) / "dump.out").read_text())


def load_golden(name: str) -> tuple[dict, np.ndarray, np.ndarray, float]:
    """Scene, stored steps, LIGGGHTS frames and tolerance of golden variant ``name``."""
    with np.load(GOLDEN / f"{name}.npz", allow_pickle=False) as data:
        return (json.loads(str(data["scene"])), data["steps"], data["frames"],
                float(data["tolerance"]))


def compare(run: tuple[np.ndarray, np.ndarray], steps: np.ndarray, frames: np.ndarray
            ) -> float:
    """:func:`liggghts_scenes.deviation` of a :func:`run_epsd3` result from ``frames``.

    ``run`` has every step; ``steps`` and ``frames`` (a golden file or a LIGGGHTS run) may
    have a subset of them.
    """
    got_steps, got = run
    index = np.searchsorted(got_steps, steps)
    assert np.array_equal(got_steps[index], steps)
    return scenes.deviation(frames, got[index])


def regenerate(variants: dict[str, dict], *, every: int, tolerance: float) -> None:
    """Run each variant with LIGGGHTS and store every ``every``-th dumped step as a golden file.

    Parameters
    ----------
    variants : dict
        File stem -> scene.
    every : int
        Stride of the stored steps.
    tolerance : float
        Stored with the file; the test applies it to :func:`liggghts_scenes.deviation`.
    """
    if LIGGGHTS is None:
        raise SystemExit("liggghts is not on PATH (apt-get install liggghts)")
    version = scenes.liggghts_version(LIGGGHTS)
    GOLDEN.mkdir(parents=True, exist_ok=True)
    for name, scene in variants.items():
        steps, frames = run_liggghts(scene, LIGGGHTS)
        keep = steps % every == 0
        np.savez_compressed(GOLDEN / f"{name}.npz", steps=steps[keep], frames=frames[keep],
                            scene=np.array(json.dumps(scene)),
                            liggghts=np.array(version.strip()), tolerance=np.array(tolerance))
        print(f"{name}: {int(keep.sum())} steps stored, epsd3 deviation "
              f"{compare(run_epsd3(scene), steps[keep], frames[keep]):.1e}")
