"""Regenerate the LIGGGHTS 3.8.0 outputs of ``tests/data/walls`` (primitive cylinders, walls
on a group, ``fix check/timestep/gran``).

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_walls.py

Each deck of :data:`DECKS` is written by :func:`deck` (epsd3's own scenes, after the patterns
of the LIGGGHTS-PUBLIC tutorials): spheres created on a lattice inside a ``zcylinder`` on a
floor and sent at its wall by ``set`` (inside contact; once at rest, once spinning), spheres
dropped on the outside of an ``xcylinder`` and of a spinning ``ycylinder``, walls that act on
one group only (once with an atom lost mid-run, which moves the group's atoms to other
indices), ``fix check/timestep/gran`` with its warnings in the thermo output, and spheres
that reach a floor and a tube between two builds of the walls' neighbor lists.
LIGGGHTS runs each in a scratch folder; the deck, its trajectory dump and (for the decks of
:data:`SCREEN`) the thermo section of its screen output are stored gzip-compressed in
``<name>/``. ``tests/test_cylinder_walls.py``
runs the same decks with ``epsd3 run`` and compares them with these files, on any machine.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).parent
OUT = ROOT / "data" / "walls"

_HEAD = """\
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.04 0.04 -0.04 0.04 0.0 0.08 units box
create_box 2 box
neighbor 0.001 bin
neigh_modify delay 0
fix mY all property/global youngsModulus peratomtype 6.0e6 8.0e6
fix mNu all property/global poissonsRatio peratomtype 0.3 0.25
fix mE all property/global coefficientRestitution peratomtypepair 2 0.6 0.7 0.7 0.5
fix mMu all property/global coefficientFriction peratomtypepair 2 0.4 0.3 0.3 0.5
fix mRf all property/global coefficientRollingFriction peratomtypepair 2 0.15 0.1 0.1 0.2
fix mRd all property/global coefficientRollingViscousDamping peratomtypepair 2 0.2 0.3 0.3 0.1
fix mK all property/global rollingStiffness scalar 2.25
fix mV all property/global characteristicVelocity scalar 0.5
"""
_DUMP = ("dump d all custom {every} dump.traj id type x y z vx vy vz omegax omegay omegaz "
         "fx fy fz tqx tqy tqz\n"
         'dump_modify d sort id format "%d %d' + " %.17g" * 15 + '"\n')


def _model(name: str) -> str:
    """The ``model ... tangential ... rolling_friction ...`` words of a contact model."""
    normal, rolling = name.split("/")
    return f"model {normal} tangential history rolling_friction {rolling}"


#: name -> (contact model, body of the deck after the properties, steps, dump interval).
DECKS: dict[str, tuple[str, str, int, int]] = {
    # (a) inside contact: nine spheres on a lattice in a zcylinder, swirling out to its wall
    "zcylinder_inside": ("hertz/epsd3", """\
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix tube all wall/gran {model} primitive type 2 zcylinder 0.02 0.001 -0.002
lattice sc 0.008
region blk block -0.01 0.01 -0.01 0.01 0.003 0.013 units box
create_atoms 1 region blk
variable vx atom 12.0*(x-0.001)-25.0*(y+0.002)
variable vy atom 12.0*(y+0.002)+25.0*(x-0.001)
set group all diameter 0.005 density 2500 vx v_vx vy v_vy omegaz 3.0
set atom 5 type 2 vz 0.2
""", 6000, 50),
    # (a) the same tube spinning about its axis (shear x: LIGGGHTS' angular velocity, rad/s)
    "zcylinder_spin": ("hooke/epsd2", """\
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix tube all wall/gran {model} primitive type 1 zcylinder 0.015 0.0015 0.001 shear x 6.0
lattice sc 0.009
region blk block -0.01 0.01 -0.01 0.01 0.002 0.012 units box
create_atoms 1 region blk
variable vx atom 15.0*(x-0.0015)
variable vy atom 15.0*(y-0.001)
set group all diameter 0.006 density 2000 vx v_vx vy v_vy
""", 6000, 50),
    # (b) outside contact: spheres dropped on a horizontal xcylinder and on a ycylinder that
    # spins (shear z), beside each other above a floor
    "cylinders_outside": ("hertz/epsd", """\
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix rod all wall/gran {model} primitive type 2 xcylinder 0.004 -0.012 0.01
fix roller all wall/gran {model} primitive type 1 ycylinder 0.005 0.012 0.015 shear z 8.0
create_atoms 1 single -0.015 -0.0125 0.017 units box
create_atoms 1 single 0.004 -0.0095 0.018 units box
create_atoms 2 single 0.0135 0.003 0.021 units box
create_atoms 2 single 0.0175 -0.004 0.024 units box
set group all diameter 0.004 density 2500
set atom 1 vx 0.05 vy 0.02
set atom 2 vx -0.04 omegax 5.0
set atom 3 vy 0.03 vz -0.1
set atom 4 vx -0.02 omegaz 4.0
""", 6000, 50),
    # (c) walls on a group: the shelf and the ring hold the type-2 spheres only, the others
    # fall through to the floor
    "group_walls": ("hertz/cdt", """\
lattice sc 0.007
region blk block -0.008 0.008 -0.008 0.008 0.012 0.02 units box
create_atoms 1 region blk
set group all diameter 0.004 density 2500 vx 0.3 vy 0.1
set atom 2 type 2
set atom 7 type 2
set atom 9 type 2 omegax 8.0
group heavy type 2
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix shelf heavy wall/gran {model} primitive type 2 zplane 0.01
fix ring heavy wall/gran {model} primitive type 2 zcylinder 0.012 0.0 0.0
""", 6000, 50),
    # (c) the same, with atom 1 (not in the group) thrown out of the top of the box: at its
    # loss the group's atoms move to other indices and the walls must follow them
    "group_walls_lost": ("hertz/cdt", """\
lattice sc 0.007
region blk block -0.008 0.008 -0.008 0.008 0.012 0.02 units box
create_atoms 1 region blk
set group all diameter 0.004 density 2500 vx 0.3 vy 0.1
set atom 1 vz 2.5
set atom 2 type 2
set atom 7 type 2
set atom 9 type 2 omegax 8.0
group heavy type 2
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix shelf heavy wall/gran {model} primitive type 2 zplane 0.01
fix ring heavy wall/gran {model} primitive type 2 zcylinder 0.012 0.0 0.0
""", 6000, 50),
    # (d) fix check/timestep/gran: its fractions in the thermo output and its warnings (the
    # Hertz limit is set low enough to be passed while the spheres are fast)
    "check_timestep": ("hertz/epsd3", """\
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix tube all wall/gran {model} primitive type 1 zcylinder 0.02 0.0 0.0
lattice sc 0.008
region blk block -0.01 0.01 -0.01 0.01 0.003 0.013 units box
create_atoms 1 region blk
set group all diameter 0.005 density 2500 vx 0.5
set atom 1 vy 1.2
fix ts all check/timestep/gran 250 0.2 0.02
thermo_style custom step atoms ke f_ts[1] f_ts[2] f_ts[3]
thermo_modify format float %.17g
thermo 500
""", 5000, 250),
    # (e) stale wall lists: with `every 50 check no` and a skin of 0.2 mm the primitive walls
    # list their particles every 50 steps only; a sphere thrown at the floor and one rolling
    # at the inside of a tube reach them between two builds, unlisted, and sink into them
    # until the next build, while a third rolls on the floor, listed all along
    # (LIGGGHTS' PrimitiveWall::buildNeighList)
    "stale_wall_lists": ("hertz/epsd3", """\
neighbor 0.0002 bin
neigh_modify every 50 delay 0 check no
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix floor all wall/gran {model} primitive type 1 zplane 0.0
fix tube all wall/gran {model} primitive type 2 zcylinder 0.02 0.0 0.0
create_atoms 1 single 0.0 0.0 0.0034 units box
create_atoms 1 single 0.009 0.0 0.0025 units box
create_atoms 2 single -0.0156 0.0 0.0025 units box
set group all diameter 0.005 density 2500
set atom 1 vx 0.1 vz -0.5 omegay 20.0
set atom 2 vx 0.2 omegay 60.0
set atom 3 vx -0.5 vy 0.05 omegaz 15.0
""", 3000, 5),
}

#: The decks whose thermo output is stored (the others print the CPU time).
SCREEN = ("check_timestep",)


def deck(name: str) -> str:
    """The input script of the scene ``name``."""
    model, body, steps, every = DECKS[name]
    words = _model(model)
    return (f"# {name}: written by tests/make_walls.py\n" + _HEAD
            + f"pair_style gran {words}\npair_coeff * *\ntimestep 2e-05\n"
            + body.format(model=words) + "fix move all nve/sphere\n"
            + _DUMP.format(every=every) + f"run {steps}\n")


def thermo_section(screen: str) -> str:
    """The lines of a run's screen output from the thermo header to the last row (the
    warnings between the rows included, the timing lines left out)."""
    lines = screen.splitlines()
    start = next(k for k, line in enumerate(lines) if line.split()[:1] == ["Step"])
    end = next(k for k in range(start, len(lines)) if lines[k].startswith("Loop time"))
    return "\n".join(lines[start:end]) + "\n"


def stored(name: str, file: str) -> str:
    """The text of a stored LIGGGHTS output (``dump.traj`` or ``screen``)."""
    return gzip.decompress((OUT / name / f"{file}.gz").read_bytes()).decode()


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    for name in DECKS:
        folder = OUT / name
        folder.mkdir(parents=True, exist_ok=True)
        text = deck(name)
        (folder / "in.deck").write_text(text)
        with tempfile.TemporaryDirectory() as tmp:
            (Path(tmp) / "in.deck").write_text(text)
            done = subprocess.run([liggghts, "-in", "in.deck", "-log", "none"], cwd=tmp,
                                  capture_output=True, text=True, timeout=600)
            if done.returncode != 0 or "ERROR" in done.stdout:
                print(done.stdout[-2000:], file=sys.stderr)
                return 1
            outputs = {"dump.traj": (Path(tmp) / "dump.traj").read_bytes()}
            if name in SCREEN:
                outputs["screen"] = thermo_section(done.stdout).encode()
            for file, data in outputs.items():
                (folder / f"{file}.gz").write_bytes(gzip.compress(data, mtime=0))
        print(f"{name}: stored {', '.join(outputs)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
