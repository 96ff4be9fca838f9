"""Box and atoms: ``region``, ``create_box``, ``lattice`` and ``create_atoms``.

Mirrors LIGGGHTS 3.8.0's ``src/region_block.cpp`` (``region ID block``, with ``units`` and
``side``), ``src/create_box.cpp``, ``src/lattice.cpp`` (orthogonal orient vectors, ``origin``,
``spacing``) and ``src/create_atoms.cpp`` (``single``, ``box``, ``region``; ``basis`` and
``units``), in their order of operations so that the atoms are created at the same bits and
in the same order. :func:`make_box` is the box half of ``create_box`` that ``read_data`` shares.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from epsd3.dem.domain import Domain
from epsd3.lexer import MAX_ATOM_TYPES, MAX_ATOMS, Command
from epsd3.liggghts.commands.common import BIG, RANDOM, SUBSET, Handler
from epsd3.material.properties import PropertyRegistry

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner


@dataclass
class Region:
    """``region ID block xlo xhi ylo yhi zlo zhi``, in box units (m).

    Attributes
    ----------
    lo, hi : numpy.ndarray, shape (3,)
        The corners (``INF`` is :data:`~epsd3.liggghts.commands.common.BIG`).
    interior : bool
        ``side in`` (True) or ``side out``.
    """

    lo: np.ndarray
    hi: np.ndarray
    interior: bool = True

    def match(self, x: np.ndarray) -> np.ndarray:
        """Points (3, n) inside (``RegBlock::inside``, bounds included) or outside."""
        inside = np.all((x >= self.lo[:, None]) & (x <= self.hi[:, None]), axis=0)
        return inside if self.interior else ~inside


@dataclass
class Lattice:
    """LIGGGHTS ``lattice`` (``src/lattice.cpp``), orthogonal orient vectors."""

    style: str
    scale: float
    basis: np.ndarray  # (nbasis, 3)
    primitive: np.ndarray  # (3, 3), columns a1 a2 a3
    rotaterow: np.ndarray  # (3, 3)
    origin: np.ndarray
    spacing: np.ndarray  # xlattice, ylattice, zlattice

    def lattice2box(self, x: np.ndarray, y: np.ndarray, z: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``Lattice::lattice2box``, elementwise, in its order of operations."""
        p, r, s = self.primitive, self.rotaterow, self.scale
        x1 = p[0, 0] * x + p[0, 1] * y + p[0, 2] * z
        y1 = p[1, 0] * x + p[1, 1] * y + p[1, 2] * z
        z1 = p[2, 0] * x + p[2, 1] * y + p[2, 2] * z
        x1, y1, z1 = x1 * s, y1 * s, z1 * s
        xn = r[0, 0] * x1 + r[0, 1] * y1 + r[0, 2] * z1
        yn = r[1, 0] * x1 + r[1, 1] * y1 + r[1, 2] * z1
        zn = r[2, 0] * x1 + r[2, 1] * y1 + r[2, 2] * z1
        o, sp = self.origin, self.spacing
        return xn + sp[0] * o[0], yn + sp[1] * o[1], zn + sp[2] * o[2]

    def box2lattice(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """``Lattice::box2lattice`` of one point."""
        o, sp = self.origin, self.spacing
        x, y, z = x - sp[0] * o[0], y - sp[1] * o[1], z - sp[2] * o[2]
        c = self.rotaterow.T
        x1 = c[0, 0] * x + c[0, 1] * y + c[0, 2] * z
        y1 = c[1, 0] * x + c[1, 1] * y + c[1, 2] * z
        z1 = c[2, 0] * x + c[2, 1] * y + c[2, 2] * z
        x1, y1, z1 = x1 / self.scale, y1 / self.scale, z1 / self.scale
        q = self._priminv()
        return (q[0, 0] * x1 + q[0, 1] * y1 + q[0, 2] * z1,
                q[1, 0] * x1 + q[1, 1] * y1 + q[1, 2] * z1,
                q[2, 0] * x1 + q[2, 1] * y1 + q[2, 2] * z1)

    def _priminv(self) -> np.ndarray:
        p = self.primitive
        det = (p[0, 0] * p[1, 1] * p[2, 2] + p[0, 1] * p[1, 2] * p[2, 0]
               + p[0, 2] * p[1, 0] * p[2, 1] - p[0, 0] * p[1, 2] * p[2, 1]
               - p[0, 1] * p[1, 0] * p[2, 2] - p[0, 2] * p[1, 1] * p[2, 0])
        q = np.empty((3, 3))
        q[0, 0] = (p[1, 1] * p[2, 2] - p[1, 2] * p[2, 1]) / det
        q[1, 0] = (p[1, 2] * p[2, 0] - p[1, 0] * p[2, 2]) / det
        q[2, 0] = (p[1, 0] * p[2, 1] - p[1, 1] * p[2, 0]) / det
        q[0, 1] = (p[0, 2] * p[2, 1] - p[0, 1] * p[2, 2]) / det
        q[1, 1] = (p[0, 0] * p[2, 2] - p[0, 2] * p[2, 0]) / det
        q[2, 1] = (p[0, 1] * p[2, 0] - p[0, 0] * p[2, 1]) / det
        q[0, 2] = (p[0, 1] * p[1, 2] - p[0, 2] * p[1, 1]) / det
        q[1, 2] = (p[0, 2] * p[1, 0] - p[0, 0] * p[1, 2]) / det
        q[2, 2] = (p[0, 0] * p[1, 1] - p[0, 1] * p[1, 0]) / det
        return q


#: The basis atoms of each lattice style, in lattice units.
LATTICE_BASIS = {
    "sc": [(0.0, 0.0, 0.0)],
    "bcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.5)],
    "fcc": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5)],
    "hcp": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 5.0 / 6.0, 0.5), (0.0, 1.0 / 3.0, 0.5)],
    "diamond": [(0.0, 0.0, 0.0), (0.0, 0.5, 0.5), (0.5, 0.0, 0.5), (0.5, 0.5, 0.0),
                (0.25, 0.25, 0.25), (0.25, 0.75, 0.75), (0.75, 0.25, 0.75),
                (0.75, 0.75, 0.25)],
    "sq": [(0.0, 0.0, 0.0)],
    "sq2": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
    "hex": [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0)],
}


def region(runner: ScriptRunner, cmd: Command) -> None:
    """``region ID block xlo xhi ylo yhi zlo zhi [units box|lattice] [side in|out]``."""
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal region command")
    if args[1] != "block":
        raise cmd.unsupported(f"region style {args[1]} is {SUBSET} (use block)")
    if len(args) < 8:
        raise cmd.error("Illegal region command")
    if args[0] in runner.regions:
        raise cmd.error("Reuse of region ID")
    scale, interior = False, True
    i = 8
    while i < len(args):
        if i + 1 >= len(args):
            raise cmd.error("Illegal region command")
        if args[i] == "units" and args[i + 1] in ("box", "lattice"):
            scale = args[i + 1] == "lattice"
        elif args[i] == "side" and args[i + 1] in ("in", "out"):
            interior = args[i + 1] == "in"
        else:
            raise cmd.unsupported(f"region keyword {args[i]!r} is {SUBSET} or malformed")
        i += 2
    bounds = []
    for k, word in enumerate(args[2:8]):
        if word in ("INF", "EDGE"):
            if runner.box_lo is None:
                raise cmd.error("Cannot use region INF or EDGE when box does not exist")
            edge = (runner.box_lo if k % 2 == 0 else runner.box_hi)[k // 2]
            bounds.append((-BIG if k % 2 == 0 else BIG) if word == "INF" else edge)
        else:
            v = cmd.to_float(word)
            if scale:
                sp = runner.lattice.spacing if runner.lattice is not None else np.ones(3)
                v *= float(sp[k // 2])
            bounds.append(v)
    lo, hi = np.array(bounds[0::2]), np.array(bounds[1::2])
    if np.any(lo > hi):
        raise cmd.error("Illegal region block command")
    runner.regions[args[0]] = Region(lo, hi, interior)


def create_box(runner: ScriptRunner, cmd: Command) -> None:
    """``create_box N region-ID`` (the region a finite block, ``side in``)."""
    if runner.box_lo is not None:
        raise cmd.error("Cannot create_box after simulation box is defined")
    if not cmd.args:
        raise cmd.error("Illegal create_box command")
    if runner.atom_style is None:
        raise cmd.unsupported("atom_style granular must come before create_box for epsd3 "
                              "(LIGGGHTS' default atom style 'atomic' has no radius)")
    if len(cmd.args) == 1:  # 3.8.0 has no simulation_domain command to make that region
        raise cmd.error("Create_box did not find region created by simulation_domain "
                        "command. Ensure that the simulation_domain command preceedes the "
                        "create_box command")
    if len(cmd.args) > 2 and cmd.args[2] == "bonds":
        raise cmd.unsupported(f"create_box ... bonds is {SUBSET}")
    n = cmd.to_int(cmd.args[0])  # words after the region are ignored, as in LIGGGHTS
    if n <= 0:
        raise cmd.error("Illegal create_box command")
    reg = runner.regions.get(cmd.args[1])
    if reg is None:
        raise cmd.error("Create_box region ID does not exist")
    if not reg.interior:  # side out: LIGGGHTS' region has no bounding box
        raise cmd.error("Create_box region does not support a bounding box")
    if np.any(np.abs(np.concatenate([reg.lo, reg.hi])) >= BIG):
        raise cmd.unsupported(f"a create_box region reaching INF or EDGE is {SUBSET}")
    make_box(runner, cmd, reg.lo.copy(), reg.hi.copy(), n)


def make_box(runner: ScriptRunner, cmd: Command, lo: np.ndarray, hi: np.ndarray,
             ntypes: int) -> None:
    """Define the box ``lo``-``hi`` (m) with ``ntypes`` atom types and its property registry.

    What ``create_box`` and ``read_data`` share (``Domain::set_initial_box`` and the checks
    LIGGGHTS makes there).
    """
    if runner.processors_error is not None:
        raise cmd.error("Specified processors != physical processors (the processors "
                        f"command at line {runner.processors_error.line}; a serial run)")
    if ntypes > MAX_ATOM_TYPES:
        raise cmd.unsupported(f"{ntypes} atom types: epsd3 follows at most "
                              f"{MAX_ATOM_TYPES} (its type-pair tables hold ntypes^2 values)")
    if runner.dimension == 2 and runner.boundary[4:6] != "pp":
        raise cmd.error("Cannot run 2d simulation with nonperiodic Z dimension")
    runner.domain = Domain.create(lo, hi, runner.boundary, runner.dimension)  # s sides move
    runner.box_lo, runner.box_hi, runner.ntypes = runner.domain.lo, runner.domain.hi, ntypes
    runner.registry = PropertyRegistry(ntypes, runner.units, runner.soft_particles,
                                       runner.hard_particles)
    runner.message("Created orthogonal box = ({:g} {:g} {:g}) to ({:g} {:g} {:g})".format(
        *lo, *hi))


def lattice(runner: ScriptRunner, cmd: Command) -> None:
    """``lattice none|STYLE SCALE [origin X Y Z] [orient D I J K] [spacing X Y Z]``."""
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal lattice command")
    style = args[0]
    if style == "none":
        if len(args) != 2:
            raise cmd.error("Illegal lattice command")
        runner.lattice = None
        return
    if style not in LATTICE_BASIS:
        raise cmd.unsupported(f"lattice style {style} is {SUBSET} or illegal")
    if (runner.dimension == 2) != (style in ("sq", "sq2", "hex")):
        raise cmd.error("Lattice style incompatible with simulation dimension")
    scale = cmd.to_float(args[1])
    if scale <= 0.0:
        raise cmd.error("Illegal lattice command")
    origin = np.zeros(3)
    orient = [np.array([1, 0, 0]), np.array([0, 1, 0]), np.array([0, 0, 1])]
    spacing = None
    a = np.eye(3)
    if style == "hex":
        a[1, 1] = math.sqrt(3.0)
    if style == "hcp":
        a[1, 1], a[2, 2] = math.sqrt(3.0), math.sqrt(8.0 / 3.0)
    i = 2
    while i < len(args):
        key = args[i]
        if key == "origin" and i + 3 < len(args):
            origin = np.array([cmd.to_float(w) for w in args[i + 1:i + 4]])
            if np.any((origin < 0.0) | (origin >= 1.0)):
                raise cmd.error("Illegal lattice command: origin must be in [0, 1)")
            i += 4
        elif key == "orient" and i + 4 < len(args) and args[i + 1] in ("x", "y", "z"):
            orient["xyz".index(args[i + 1])] = np.array(
                [cmd.to_int(w) for w in args[i + 2:i + 5]])
            i += 5
        elif key == "spacing" and i + 3 < len(args):
            spacing = np.array([cmd.to_float(w) for w in args[i + 1:i + 4]])
            if np.any(spacing <= 0.0):
                raise cmd.error("Lattice spacings are invalid")
            i += 4
        else:
            raise cmd.unsupported(f"lattice keyword {key!r} is {SUBSET} or malformed")
    ox, oy, oz = orient
    if ox @ oy or oy @ oz or ox @ oz:
        raise cmd.error("Lattice orient vectors are not orthogonal")
    if np.cross(ox, oy) @ oz <= 0:
        raise cmd.error("Lattice orient vectors are not right-handed")
    if runner.dimension == 2 and (origin[2] != 0.0 or ox[2] or oy[2] or oz[0] or oz[1]):
        raise cmd.error("Lattice settings are not compatible with 2d simulation")
    rot = np.array([o / math.sqrt(float(o @ o)) for o in orient])
    lat = Lattice(style, scale, np.array(LATTICE_BASIS[style]), a, rot, origin, np.zeros(3))
    if spacing is None:
        corners = np.array([[x, y, z] for z in (0.0, 1.0) for y in (0.0, 1.0)
                            for x in (0.0, 1.0)]).T
        bx, by, bz = lat.lattice2box(corners[0], corners[1], corners[2])
        lat.spacing = np.array([bx.max() - bx.min(), by.max() - by.min(),
                                bz.max() - bz.min()])
    else:
        lat.spacing = spacing * scale
    runner.lattice = lat
    runner.message("Lattice spacing in x,y,z = {:g} {:g} {:g}".format(*lat.spacing))


def create_atoms(runner: ScriptRunner, cmd: Command) -> None:
    """``create_atoms T single X Y Z|box|region ID [units box|lattice] [basis M T] [remap]``."""
    runner.need_box(cmd, "Create_atoms")
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal create_atoms command")
    itype = cmd.to_int(args[0])
    if not 1 <= itype <= runner.ntypes:
        raise cmd.error("Invalid atom type in create_atoms command")
    style = args[1]
    if style == "random":
        raise cmd.unsupported("create_atoms random: " + RANDOM)
    if style == "single":
        if len(args) < 5:
            raise cmd.error("Illegal create_atoms command")
        xone = np.array([cmd.to_float(w) for w in args[2:5]])
        i = 5
    elif style == "region":
        if len(args) < 3 or args[2] not in runner.regions:
            raise cmd.error("Create_atoms region ID does not exist")
        i = 3
    elif style == "box":
        i = 2
    else:
        raise cmd.error("Illegal create_atoms command")
    scale = False
    nbasis = 0 if runner.lattice is None else len(runner.lattice.basis)
    basistype = [itype] * nbasis
    while i < len(args):
        key = args[i]
        if key == "units" and i + 1 < len(args) and args[i + 1] in ("box", "lattice"):
            scale, i = args[i + 1] == "lattice", i + 2
        elif key == "basis" and i + 2 < len(args):
            b, t = cmd.to_int(args[i + 1]), cmd.to_int(args[i + 2])
            if not (1 <= b <= nbasis and 1 <= t <= runner.ntypes):
                raise cmd.error("Invalid basis setting in create_atoms command")
            basistype[b - 1] = t
            i += 3
        elif key == "remap" and i + 1 < len(args) and args[i + 1] in ("yes", "no"):
            i += 2
        else:
            raise cmd.unsupported(f"create_atoms keyword {key!r} is {SUBSET} or malformed")
    assert runner.box_lo is not None and runner.box_hi is not None
    lo, hi = runner.box_lo.copy(), runner.box_hi.copy()
    if style == "single":
        if scale:
            if runner.lattice is None:
                raise cmd.error("Use of create_atoms with undefined lattice")
            xone = xone * runner.lattice.spacing
        if np.all((xone >= lo) & (xone < hi)):
            runner.add_atoms(xone[:, None], np.array([itype]))
        else:
            runner.message("Created 0 atoms")
        return
    if runner.lattice is None:
        raise cmd.error("Cannot create atoms with undefined lattice")
    for d in range(3):  # periodic: the insertion box is shifted by EPSILON
        if runner.boundary[2 * d] == "p":
            eps = (hi[d] - lo[d]) * 1.0e-6
            lo[d] -= eps
            hi[d] -= 2.0 * eps
    x, types = _lattice_points(runner, cmd, args[2] if style == "region" else None, basistype)
    inside = np.all((x >= lo[:, None]) & (x < hi[:, None]), axis=0)
    runner.add_atoms(x[:, inside], types[inside])


def _lattice_points(runner: ScriptRunner, cmd: Command, region_id: str | None,
                    basistype: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """``CreateAtoms::add_lattice``: candidate points in LIGGGHTS' loop order."""
    lat = runner.lattice
    assert lat is not None and runner.box_lo is not None and runner.box_hi is not None
    lo, hi = runner.box_lo, runner.box_hi
    pts = [lat.box2lattice(x, y, z) for z in (lo[2], hi[2]) for y in (lo[1], hi[1])
           for x in (lo[0], hi[0])]
    mins = [min(p[d] for p in pts) for d in range(3)]
    maxs = [max(p[d] for p in pts) for d in range(3)]
    if not all(math.isfinite(m) for m in (*mins, *maxs)):
        raise cmd.unsupported("the lattice spacing is too small for this box: "
                              "the count of lattice points is not finite")
    lows = [int(m) - 1 - (m < 0.0) for m in mins]
    highs = [int(m) + 1 for m in maxs]
    count = math.prod(h - lo + 1 for lo, h in zip(lows, highs, strict=True))
    count *= len(lat.basis)
    if count > MAX_ATOMS:
        raise cmd.unsupported(
            f"create_atoms would try {count:.3g} lattice points; epsd3 creates at most "
            f"{MAX_ATOMS} atoms (a coarser lattice or a smaller region/box)")
    k, j, i = np.meshgrid(np.arange(lows[2], highs[2] + 1), np.arange(lows[1], highs[1] + 1),
                          np.arange(lows[0], highs[0] + 1), indexing="ij")
    cells = np.stack([i.ravel(), j.ravel(), k.ravel()]).astype(np.float64)
    lx = (cells[0][:, None] + lat.basis[:, 0][None, :]).ravel()
    ly = (cells[1][:, None] + lat.basis[:, 1][None, :]).ravel()
    lz = (cells[2][:, None] + lat.basis[:, 2][None, :]).ravel()
    types = np.tile(np.array(basistype, dtype=np.int64), cells.shape[1])
    x = np.stack(lat.lattice2box(lx, ly, lz))
    if region_id is not None:
        keep = runner.regions[region_id].match(x)
        x, types = x[:, keep], types[keep]
    return x, types


COMMANDS: dict[str, Handler] = {
    "region": region,
    "create_box": create_box,
    "lattice": lattice,
    "create_atoms": create_atoms,
}
