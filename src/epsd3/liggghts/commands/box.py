"""Box and atoms: ``region``, ``create_box``, ``lattice`` and ``create_atoms``.

Mirrors LIGGGHTS 3.8.0's ``src/region_block.cpp`` (``region ID block``, with ``units`` and
``side``), ``src/create_box.cpp``, ``src/lattice.cpp`` (orthogonal orient vectors, ``origin``,
``spacing``) and ``src/create_atoms.cpp`` (``single``, ``box``, ``region``, ``random``;
``basis`` and ``units``), in their order of operations so that the atoms are created at the
same bits and in the same order. :func:`make_box` is the box half of ``create_box`` that
``read_data`` shares.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from epsd3.lexer import MAX_ATOM_TYPES, MAX_ATOMS, Command
from epsd3.liggghts.commands.atoms import park_miller
from epsd3.liggghts.commands.common import BIG, SUBSET, Handler
from epsd3.liggghts.commands.setup import PERIODIC
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.regions import make_region
from epsd3.material.properties import PropertyRegistry

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner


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
    """``region ID STYLE args [keywords]`` or ``region ID delete`` (``Domain::add_region``);
    the styles are :data:`~epsd3.liggghts.regions.REGION_STYLES`."""
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal region command")
    if args[1] == "delete":
        if args[0] not in runner.regions:
            raise cmd.error("Delete region ID does not exist")
        del runner.regions[args[0]]
        return
    if args[0] in runner.regions:
        raise cmd.error("Reuse of region ID")
    runner.regions[args[0]] = make_region(cmd, runner, lattice_spacing(runner))


def lattice_spacing(runner: ScriptRunner) -> np.ndarray:
    """``xlattice ylattice zlattice`` (m): LIGGGHTS' lattice is ``none 1.0`` until one is set."""
    return runner.lattice.spacing if runner.lattice is not None else np.ones(3)


def create_box(runner: ScriptRunner, cmd: Command) -> None:
    """``create_box N region-ID``: the box is the region's bounding box (``side in``)."""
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
    if reg.extent is None:  # side out: LIGGGHTS' region has no bounding box
        raise cmd.error("Create_box region does not support a bounding box")
    lo, hi = reg.extent
    if np.any(np.abs(np.concatenate([lo, hi])) >= BIG):
        raise cmd.unsupported(f"a create_box region reaching INF or EDGE is {SUBSET}")
    make_box(runner, cmd, lo.copy(), hi.copy(), n)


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
    periodic = [d for d in range(3) if runner.boundary[2 * d] == "p"]
    if periodic and (periodic != [2] or runner.dimension != 2):
        raise cmd.unsupported(PERIODIC)
    runner.box_lo, runner.box_hi, runner.ntypes = lo, hi, ntypes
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
        scale = cmd.to_float(args[1])  # no atoms, but the spacing of units lattice
        if scale <= 0.0:
            raise cmd.error("Illegal lattice command")
        runner.lattice = Lattice("none", scale, np.zeros((0, 3)), np.eye(3), np.eye(3),
                                 np.zeros(3), np.full(3, scale))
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
    """``create_atoms T single X Y Z|box|region ID [units box|lattice] [basis M T] [remap]
    [all_in D]`` (``all_in``: only the points of the region farther than D from its surface,
    ``match_shrinkby_cut``)."""
    runner.need_box(cmd, "Create_atoms")
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal create_atoms command")
    itype = cmd.to_int(args[0])
    if not 1 <= itype <= runner.ntypes:
        raise cmd.error("Invalid atom type in create_atoms command")
    style = args[1]
    if style == "random":
        _create_random(runner, cmd, itype)
        return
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
    scale, all_in = False, None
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
        elif key == "all_in" and i + 1 < len(args):
            all_in, i = cmd.to_float(args[i + 1]), i + 2
            if all_in <= 0.0:
                raise cmd.error("Illegal create_atoms command, 'all_in' > 0 required")
        else:
            raise cmd.unsupported(f"create_atoms keyword {key!r} is {SUBSET} or malformed")
    if all_in is not None and style != "region":
        raise cmd.error("Illegal create_atoms command, 'all_in' can only be used together "
                        "with region")
    assert runner.box_lo is not None and runner.box_hi is not None
    lo, hi = runner.box_lo.copy(), runner.box_hi.copy()
    if style == "single":
        if scale:
            xone = xone * lattice_spacing(runner)
        if np.all((xone >= lo) & (xone < hi)):
            runner.add_atoms(xone[:, None], np.array([itype]))
        else:
            runner.message("Created 0 atoms")
        return
    if nbasis == 0:
        raise cmd.error("Cannot create atoms with undefined lattice")
    for d in range(3):  # periodic: the insertion box is shifted by EPSILON
        if runner.boundary[2 * d] == "p":
            eps = (hi[d] - lo[d]) * 1.0e-6
            lo[d] -= eps
            hi[d] -= 2.0 * eps
    x, types = _lattice_points(runner, cmd, args[2] if style == "region" else None, basistype,
                               all_in)
    inside = np.all((x >= lo[:, None]) & (x < hi[:, None]), axis=0)
    runner.add_atoms(x[:, inside], types[inside])


def _create_random(runner: ScriptRunner, cmd: Command, itype: int) -> None:
    """``create_atoms T random N SEED REGION|NULL [keywords]`` (``CreateAtoms::add_random``).

    LIGGGHTS 3.8.0 seeds its Park-Miller generator with the *count* word N, not SEED (its
    constructor copies ``arg[2]``); each atom draws x, y, z in the box (cut to the region's
    extent) until the point is in the region.
    """
    args = cmd.args
    if len(args) < 5:
        raise cmd.error("Illegal create_atoms command")
    count = cmd.to_int(args[2])
    reg = None
    if args[4] != "NULL":
        reg = runner.regions.get(args[4])
        if reg is None:
            raise cmd.error("Create_atoms region ID does not exist")
    i = 5
    while i < len(args):
        if args[i] in ("units", "remap") and i + 1 < len(args):
            i += 2
        elif args[i] == "basis" and i + 2 < len(args):
            i += 3
        else:
            raise cmd.unsupported(f"create_atoms keyword {args[i]!r} is {SUBSET} or malformed")
    if count < 0:
        raise cmd.error("Illegal create_atoms command")
    park = park_miller(cmd, random_seed(cmd, args[2]))
    assert runner.box_lo is not None and runner.box_hi is not None
    lo, hi = runner.box_lo.copy(), runner.box_hi.copy()
    zmid = lo[2] + 0.5 * (hi[2] - lo[2])
    extent = reg.extent if reg is not None else None  # None: LIGGGHTS' bboxflag 0
    if extent is not None:
        lo, hi = np.maximum(lo, extent[0]), np.minimum(hi, extent[1])
    if np.any(lo > hi):
        raise cmd.error("No overlap of box and region for create_atoms")
    points = []
    for _ in range(count):
        while True:
            xone = [float(lo[d] + park.uniform() * (hi[d] - lo[d])) for d in range(3)]
            if runner.dimension == 2:
                xone[2] = float(zmid)
            if reg is None or bool(reg.match(np.array(xone)[:, None])[0]):
                break
        if all(runner.box_lo[d] <= xone[d] < runner.box_hi[d] for d in range(3)):
            points.append(xone)
    x = np.array(points, dtype=np.float64).reshape(-1, 3).T.copy()
    runner.add_atoms(x, np.full(x.shape[1], itype, dtype=np.int64))


def _lattice_points(runner: ScriptRunner, cmd: Command, region_id: str | None,
                    basistype: list[int], all_in: float | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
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
        reg = runner.regions[region_id]
        keep = reg.match(x) if all_in is None else reg.match_shrinkby_cut(x, all_in)
        x, types = x[:, keep], types[keep]
    return x, types


COMMANDS: dict[str, Handler] = {
    "region": region,
    "create_box": create_box,
    "lattice": lattice,
    "create_atoms": create_atoms,
}
