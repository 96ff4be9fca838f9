"""``write_data FILE [pair ii|ij] [tag_offset N]``: the state as a LIGGGHTS data file.

Mirrors LIGGGHTS 3.8.0's ``src/write_data.cpp`` and ``AtomVecSphere::write_data`` /
``write_vel`` (``src/atom_vec_sphere.cpp``) for atom style granular: a ``*`` in the name
becomes the current step; the system is initialised first (``lmp->init()``: the checks of a
run's setup, and atoms outside a non-periodic box are lost, as at a run); then the header
(``N atoms``, ``N atom types``, the box bounds with ``%-1.16e``), the ``Atoms`` section
(``id type diameter density x y z ix iy iz``, the density recomputed from the mass as
``m / (4 pi/3 r^3)``) and the ``Velocities`` section (``id vx vy vz omegax omegay
omegaz``). Granular pair styles write no coefficients, so ``pair`` changes nothing, and
``tag_offset N`` adds N to every ID (and writes the largest to the file ``max_tag``, as
LIGGGHTS does). 17 significant digits make every position and velocity read back bit for
bit by ``read_data``; the mass then is LIGGGHTS' ``4 pi/3 r^3 density`` of the written
density, as when LIGGGHTS reads the file. Image flags are 0 (epsd3 does not track them).
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING

import numpy as np

from epsd3.cnumber import atoi
from epsd3.lexer import Command
from epsd3.liggghts.commands import run
from epsd3.liggghts.commands.common import Handler
from epsd3.liggghts.dump import resolve

if TYPE_CHECKING:
    from epsd3.dem.particles import Particles
    from epsd3.liggghts.script import ScriptRunner

__all__ = ["COMMANDS", "data_text", "format_data", "write_data"]


def write_data(runner: ScriptRunner, cmd: Command) -> None:
    """``write_data FILE [pair ii|ij] [tag_offset N]`` (``WriteData::command``)."""
    runner.need_box(cmd, "Write_data")
    if not cmd.args:
        raise cmd.error("Illegal write_data command")
    name = cmd.args[0].replace("*", str(runner.step), 1)
    offset, tagged, i = 0, False, 1
    while i < len(cmd.args):
        key = cmd.args[i]
        if key not in ("pair", "tag_offset") or i + 2 > len(cmd.args) or (
                key == "pair" and cmd.args[i + 1] not in ("ii", "ij")):
            raise cmd.error("Illegal write_data command")
        if key == "tag_offset":
            offset, tagged = atoi(cmd.args[i + 1]), True
        i += 2
    run.init_system(runner, cmd)
    path = resolve(runner.folder, name)
    if runner.dry_run:
        if not path.parent.is_dir() and os.path.normpath(path.parent) not in runner.folders:
            raise cmd.error(f"Cannot open data file {name}")
        return
    runner.message("System init for write_data ...")
    try:
        with open(path, "w") as out:
            out.write(data_text(runner, offset))
        if tagged:
            ids = runner.p.id
            with open(resolve(runner.folder, "max_tag"), "w") as out:
                out.write(f"{(int(ids.max()) if ids.size else 0) + offset}\n")
    except OSError:
        raise cmd.error(f"Cannot open data file {name}") from None
    runner.files.append(path)


def data_text(runner: ScriptRunner, offset: int = 0) -> str:
    """The data file of the runner's state, as ``WriteData::write`` writes it."""
    assert runner.box_lo is not None and runner.box_hi is not None
    p = runner.p
    r = p.radius
    with np.errstate(divide="ignore", invalid="ignore"):  # r = 0: the mass is written
        density = np.where(r == 0.0, p.mass, p.mass / (4.0 * math.pi / 3.0 * r * r * r))
    title = (f"LAMMPS data file via write_data, version epsd3 (LIGGGHTS-PUBLIC 3.8.0 "
             f"layout), timestep = {runner.step}")
    return format_data(title, p, density, runner.box_lo, runner.box_hi, runner.ntypes,
                       offset=offset)


def format_data(title: str, p: Particles, density: np.ndarray, lo: np.ndarray,
                hi: np.ndarray, ntypes: int, *, offset: int = 0,
                rows: np.ndarray | None = None) -> str:
    """A granular data file in ``WriteData::write``'s layout (the one formatter of both
    ``write_data`` and :func:`epsd3.liggghts.write_deck.write_deck`).

    Parameters
    ----------
    title : str
        The first line.
    p : Particles
    density : numpy.ndarray, shape (n,)
        The density written for each particle, in kg/m^3 (kg/m^2 for discs).
    lo, hi : numpy.ndarray, shape (3,)
        The box in m.
    ntypes : int
        Atom types.
    offset : int, default 0
        Added to every ID.
    rows : numpy.ndarray of int, optional
        The particles in the order of the file (the local order ``read_data`` restores);
        default their index order.

    Returns
    -------
    str
        Numbers with 17 significant digits (``%-1.16e``): ``read_data`` reads every
        position, velocity, diameter and density back bit for bit.
    """
    lines = [title, "", f"{p.n} atoms", f"{ntypes} atom types", ""]
    for d, axis in enumerate("xyz"):
        lines.append(f"{lo[d]:<1.16e} {hi[d]:<1.16e} {axis}lo {axis}hi")
    if p.n:
        order = range(p.n) if rows is None else [int(k) for k in rows]
        r = p.radius
        lines += ["", "Atoms", ""]
        for k in order:
            lines.append(f"{int(p.id[k]) + offset} {int(p.type[k])} {2.0 * r[k]:<1.16e} "
                         f"{density[k]:<1.16e} {p.x[0, k]:<1.16e} {p.x[1, k]:<1.16e} "
                         f"{p.x[2, k]:<1.16e} 0 0 0")
        lines += ["", "Velocities", ""]
        for k in order:
            lines.append(f"{int(p.id[k]) + offset} {p.v[0, k]:<1.16e} {p.v[1, k]:<1.16e} "
                         f"{p.v[2, k]:<1.16e} {p.omega[0, k]:<1.16e} {p.omega[1, k]:<1.16e} "
                         f"{p.omega[2, k]:<1.16e}")
    return "\n".join(lines) + "\n"


COMMANDS: dict[str, Handler] = {"write_data": write_data}
