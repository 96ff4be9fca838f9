"""Moving, setting and deleting atoms: ``displace_atoms``, ``velocity`` and ``delete_atoms``.

Mirrors LIGGGHTS 3.8.0's ``src/displace_atoms.cpp`` (``move``, ``ramp``, ``random``,
``rotate``; ``units box`` is 3.8.0's default), ``src/velocity.cpp`` (``set``, ``ramp``,
``zero linear|angular|angularIndividual``; 3.8.0 has no ``create`` and no ``scale``, and
``setAngular`` needs an atom style with ``angmom``) and ``src/delete_atoms.cpp`` (``group``,
``region``, ``overlap``, ``porosity``; ``compress yes`` by default), in their order of
operations, so that the atoms move, get their velocities and are deleted and renumbered as in
LIGGGHTS.

``displace_atoms random`` re-seeds LIGGGHTS' Park-Miller generator from the seed and each
atom's position (``RanPark::reset(seed, x)``), so what each atom draws does not depend on the
atom order. ``delete_atoms`` fills each deleted atom's slot with the last atom
(``AtomVec::copy(nlocal-1, i)``), and ``compress yes`` then numbers the atoms 1, 2, ... in that
order (``Atom::tag_extend``); ``overlap`` and ``porosity`` decide atom after atom. They go
through LIGGGHTS' local order (:class:`~epsd3.dem.ordering.LocalOrder`, which follows its
spatial sorts and deletions).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from epsd3.lexer import Command
from epsd3.liggghts.commands.common import SUBSET, Handler, csum
from epsd3.liggghts.commands.run_settings import skin
from epsd3.liggghts.grammar.seeds import random_seed
from epsd3.liggghts.random_numbers import Marsaglia, ParkMiller

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner


def _scales(runner: ScriptRunner, cmd: Command, words: tuple[str, ...]) -> np.ndarray:
    """``units box|lattice`` of the trailing options: the lattice spacings or ones."""
    lattice = False
    i = 0
    while i < len(words):
        if words[i] != "units" or i + 1 >= len(words) or words[i + 1] not in ("box", "lattice"):
            raise cmd.error(f"Illegal {cmd.name} command")
        lattice = words[i + 1] == "lattice"
        i += 2
    if lattice and runner.lattice is not None:
        return runner.lattice.spacing.astype(np.float64)
    return np.ones(3)  # box, or LIGGGHTS' default lattice "none 1.0"


def clamped_fraction(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """``(x - lo)/(hi - lo)`` clamped to [0, 1] by LIGGGHTS' ``MAX`` and ``MIN`` macros (a NaN
    of ``lo == hi`` becomes 0, as the C comparisons make it)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = (x - lo) / (hi - lo)
    fraction = np.where(fraction > 0.0, fraction, 0.0)
    return np.where(fraction < 1.0, fraction, 1.0)


def park_miller(cmd: Command, seed: int) -> ParkMiller:
    """A :class:`ParkMiller` generator for a command's seed (``RanPark(lmp, word)``)."""
    try:
        return ParkMiller(seed)
    except ValueError:  # 2**31 - 1 passes LIGGGHTS' prime rule; RanPark then draws only 0
        raise cmd.unsupported(f"the seed {seed} (2**31 - 1) makes LIGGGHTS' Park-Miller "
                              "generator degenerate: use another prime seed") from None


def _axis(cmd: Command, word: str) -> int:
    if word not in ("x", "y", "z"):
        raise cmd.error(f"Illegal {cmd.name} ramp command")
    return "xyz".index(word)


def displace_atoms(runner: ScriptRunner, cmd: Command) -> None:
    """``displace_atoms group move|ramp|random|rotate ... [units box|lattice]``."""
    runner.need_box(cmd, "Displace_atoms")
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal displace_atoms command")
    runner.message("Displacing atoms ...")
    sel = np.flatnonzero(_group(runner, cmd, args[0], "displace_atoms"))
    first = {"move": 5, "ramp": 8, "random": 6, "rotate": 9}.get(args[1])
    if first is None or len(args) < first:
        raise cmd.error("Illegal displace_atoms command")
    scale = _scales(runner, cmd, args[first:])
    x = runner.p.x
    if args[1] == "move":
        for d in range(3):
            x[d, sel] += scale[d] * cmd.to_float(args[2 + d])
    elif args[1] == "ramp":
        d_dim = _axis(cmd, args[2])
        d_lo, d_hi = (scale[d_dim] * cmd.to_float(w) for w in args[3:5])
        c_dim = _axis(cmd, args[5])
        c_lo, c_hi = (scale[c_dim] * cmd.to_float(w) for w in args[6:8])
        x[d_dim, sel] += d_lo + clamped_fraction(x[c_dim, sel], c_lo, c_hi) * (d_hi - d_lo)
    elif args[1] == "random":
        delta = [scale[d] * cmd.to_float(args[2 + d]) for d in range(3)]
        seed = random_seed(cmd, args[5])  # RanPark(lmp, arg[5]): atoi and the prime rule
        park = ParkMiller(1)  # re-seeded for every atom
        for i in sel.tolist():
            park.reset_from(seed, (float(x[0, i]), float(x[1, i]), float(x[2, i])))
            for d in range(3):
                x[d, i] += delta[d] * 2.0 * (park.uniform() - 0.5)
    else:
        _rotate(runner, cmd, sel, scale)
    _remap(runner, cmd)
    runner.index_of = runner.views = None


def _rotate(runner: ScriptRunner, cmd: Command, sel: np.ndarray, scale: np.ndarray) -> None:
    """``rotate Px Py Pz Rx Ry Rz theta``: right-hand rule about the axis R through P."""
    point = [scale[d] * cmd.to_float(w) for d, w in enumerate(cmd.args[2:5])]
    axis = [cmd.to_float(w) for w in cmd.args[5:8]]
    theta = cmd.to_float(cmd.args[8])
    if runner.dimension == 2 and (axis[0] != 0.0 or axis[1] != 0.0):
        raise cmd.error("Invalid displace_atoms rotate axis for 2d")
    length = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    if length == 0.0:
        raise cmd.error("Zero length rotation vector with displace_atoms")
    r = [a / length for a in axis]
    sine, cosine = math.sin(math.pi * theta / 180.0), math.cos(math.pi * theta / 180.0)
    x = runner.p.x
    d = [x[k, sel] - point[k] for k in range(3)]
    ddotr = d[0] * r[0] + d[1] * r[1] + d[2] * r[2]
    c = [ddotr * r[k] for k in range(3)]
    a = [d[k] - c[k] for k in range(3)]
    b = [r[1] * a[2] - r[2] * a[1], r[2] * a[0] - r[0] * a[2], r[0] * a[1] - r[1] * a[0]]
    for k in range(3 if runner.dimension == 3 else 2):
        x[k, sel] = point[k] + c[k] + (a[k] * cosine + b[k] * sine)


def _remap(runner: ScriptRunner, cmd: Command) -> None:
    """``Domain::remap`` of every atom: back into the box in each periodic dimension."""
    assert runner.box_lo is not None and runner.box_hi is not None
    x = runner.p.x
    for d in range(3):
        if runner.boundary[2 * d] != "p":
            continue
        lo, hi = runner.box_lo[d], runner.box_hi[d]
        period = hi - lo
        row = x[d]
        if np.any(np.abs(row - lo) > 1e6 * period):  # also inf; NaN compares false
            raise cmd.unsupported("displace_atoms moved an atom more than a million box "
                                  "lengths in a periodic dimension: LIGGGHTS' remap() would "
                                  "loop over the periods (forever for inf)")
        while np.any(row < lo):
            row[row < lo] += period
        while np.any(row >= hi):
            row[row >= hi] -= period
        np.maximum(row, lo, out=row)


def _group(runner: ScriptRunner, cmd: Command, name: str, what: str) -> np.ndarray:
    if name not in runner.groups:
        raise cmd.error(f"Could not find {what} group ID")
    return runner.groups[name]


# ---------------------------------------------------------------------- velocity
_VELOCITY_FIRST = {"set": 5, "setAngular": 5, "ramp": 8, "zero": 3}
_VELOCITY_OPTIONS = {"dist": ("uniform", "gaussian"), "sum": ("no", "yes"),
                     "mom": ("no", "yes"), "rot": ("no", "yes"),
                     "loop": ("all", "local", "geom"), "units": ("box", "lattice")}


def velocity(runner: ScriptRunner, cmd: Command) -> None:
    """``velocity group set|setAngular|ramp|zero ... [keyword value ...]`` of LIGGGHTS 3.8.0."""
    args = cmd.args
    if len(args) < 2:
        raise cmd.error("Illegal velocity command")
    runner.need_box(cmd, "Velocity")
    if runner.p.n == 0:
        raise cmd.error("Velocity command with no atoms existing")
    mask = _group(runner, cmd, args[0], "velocity")
    first = _VELOCITY_FIRST.get(args[1])
    if first is None or len(args) < first:
        raise cmd.error("Illegal velocity command")
    options = {"sum": "no", "units": "box"}
    i = first
    while i < len(args):
        key = args[i]
        if key == "rigid":
            raise cmd.unsupported(f"velocity ... rigid is {SUBSET} (no rigid fixes)")
        if key not in _VELOCITY_OPTIONS or i + 1 >= len(args) or \
                args[i + 1] not in _VELOCITY_OPTIONS[key]:
            raise cmd.error("Illegal velocity command")
        options[key] = args[i + 1]
        i += 2
    add = options["sum"] == "yes"
    scale = np.ones(3)
    if options["units"] == "lattice" and runner.lattice is not None:
        scale = runner.lattice.spacing.astype(np.float64)
    if args[1] in ("set", "setAngular"):
        _velocity_set(runner, cmd, mask, scale, add)
    elif args[1] == "ramp":
        _velocity_ramp(runner, cmd, mask, scale, add)
    else:
        _velocity_zero(runner, cmd, mask)
    runner.index_of = runner.views = None


def _velocity_set(runner: ScriptRunner, cmd: Command, mask: np.ndarray, scale: np.ndarray,
                  add: bool) -> None:
    """``set vx vy vz``: constants (times the scale), NULL, or equal-/atom-style ``v_name``."""
    words = cmd.args[2:5]
    kinds, values = [], []
    for d, word in enumerate(words):
        if word.startswith("v_"):
            name = word[2:]
            if name not in runner.variables:
                raise cmd.error("Variable name for velocity set does not exist")
            style = runner.variables.style(name)
            if style not in ("equal", "atom"):
                raise cmd.error("Variable for velocity set is invalid style")
            kinds.append(style)
            values.append(name)
        elif word == "NULL":
            kinds.append("none")
            values.append(0.0)
        else:
            kinds.append("constant")
            values.append(cmd.to_float(word) * scale[d])
    if runner.dimension == 2:
        if kinds[2] == "constant" and values[2] != 0.0:
            raise cmd.error("Cannot set non-zero z velocity for 2d simulation")
        if kinds[2] in ("equal", "atom"):
            raise cmd.error("Cannot set variable z velocity for 2d simulation")
    if cmd.args[1] == "setAngular":
        raise cmd.error("setAngular requires the atom property 'angmom' as defined by "
                        "atom_style ellipsoid.")
    sel = np.flatnonzero(mask)
    v = runner.p.v
    for d in range(3):  # x, y, z evaluated in this order, as LIGGGHTS does
        if kinds[d] == "equal":
            values[d] = float(runner.variables.evaluate(values[d], runner))
        elif kinds[d] == "atom":
            values[d] = np.asarray(runner.variables.evaluate(values[d], runner, group=mask))[sel]
    for d in range(3):
        if kinds[d] == "none":
            continue
        if add:
            v[d, sel] += values[d]
        else:
            v[d, sel] = values[d]


def _velocity_ramp(runner: ScriptRunner, cmd: Command, mask: np.ndarray, scale: np.ndarray,
                   add: bool) -> None:
    """``ramp vdim vlo vhi dim clo chi``: a velocity component linear in a coordinate."""
    args = cmd.args
    names = ("vx", "vy", "vz")
    if args[2] not in names:
        raise cmd.error("Illegal velocity command")
    v_dim = names.index(args[2])
    if v_dim == 2 and runner.dimension == 2:
        raise cmd.error("Velocity ramp in z for a 2d problem")
    v_lo, v_hi = (scale[v_dim] * cmd.to_float(w) for w in args[3:5])
    if args[5] not in ("x", "y", "z"):
        raise cmd.error("Illegal velocity command")
    c_dim = "xyz".index(args[5])
    c_lo, c_hi = (scale[c_dim] * cmd.to_float(w) for w in args[6:8])
    sel = np.flatnonzero(mask)
    ramp = v_lo + clamped_fraction(runner.p.x[c_dim, sel], c_lo, c_hi) * (v_hi - v_lo)
    if add:
        runner.p.v[v_dim, sel] += ramp
    else:
        runner.p.v[v_dim, sel] = ramp


def _velocity_zero(runner: ScriptRunner, cmd: Command, mask: np.ndarray) -> None:
    """``zero linear|angular|angularIndividual`` (``Group::vcm``, ``xcm``, ``angmom``...)."""
    what = cmd.args[2]
    if what not in ("linear", "angular", "angularIndividual"):
        raise cmd.error("Illegal velocity command")
    sel = np.flatnonzero(mask)
    p = runner.p
    if what == "angularIndividual":
        p.omega[:, sel] = 0.0
        return
    if sel.size == 0:
        raise cmd.error("Cannot zero momentum of no atoms")
    # on a dry run's stale state this is stale too, and whatever reads it says so
    m, x, v = p.mass[sel], p.x[:, sel], p.v[:, sel]
    total = csum(m)
    if what == "linear":
        vcm = [csum(v[d] * m) for d in range(3)]
        if total > 0.0:
            vcm = [c / total for c in vcm]
        for d in range(3):
            p.v[d, sel] -= vcm[d]
        return
    xcm = [csum(x[d] * m) for d in range(3)]
    if total > 0.0:
        xcm = [c / total for c in xcm]
    dx, dy, dz = (x[d] - xcm[d] for d in range(3))
    angmom = [csum(m * (dy * v[2] - dz * v[1])), csum(m * (dz * v[0] - dx * v[2])),
              csum(m * (dx * v[1] - dy * v[0]))]
    inertia = np.empty((3, 3))
    inertia[0, 0] = csum(m * (dy * dy + dz * dz))
    inertia[1, 1] = csum(m * (dx * dx + dz * dz))
    inertia[2, 2] = csum(m * (dx * dx + dy * dy))
    inertia[0, 1] = inertia[1, 0] = csum(-(m * dx * dy))
    inertia[1, 2] = inertia[2, 1] = csum(-(m * dy * dz))
    inertia[0, 2] = inertia[2, 0] = csum(-(m * dx * dz))
    w = _omega(angmom, inertia)
    p.v[0, sel] -= w[1] * dz - w[2] * dy
    p.v[1, sel] -= w[2] * dx - w[0] * dz
    p.v[2, sel] -= w[0] * dy - w[1] * dx


def _omega(angmom: list[float], t: np.ndarray) -> list[float]:
    """``Group::omega``: the inertia tensor inverted by cofactors, times the momentum."""
    inv = [[t[1, 1] * t[2, 2] - t[1, 2] * t[2, 1], -(t[0, 1] * t[2, 2] - t[0, 2] * t[2, 1]),
            t[0, 1] * t[1, 2] - t[0, 2] * t[1, 1]],
           [-(t[1, 0] * t[2, 2] - t[1, 2] * t[2, 0]), t[0, 0] * t[2, 2] - t[0, 2] * t[2, 0],
            -(t[0, 0] * t[1, 2] - t[0, 2] * t[1, 0])],
           [t[1, 0] * t[2, 1] - t[1, 1] * t[2, 0], -(t[0, 0] * t[2, 1] - t[0, 1] * t[2, 0]),
            t[0, 0] * t[1, 1] - t[0, 1] * t[1, 0]]]
    det = (t[0, 0] * t[1, 1] * t[2, 2] + t[0, 1] * t[1, 2] * t[2, 0]
           + t[0, 2] * t[1, 0] * t[2, 1] - t[0, 0] * t[1, 2] * t[2, 1]
           - t[0, 1] * t[1, 0] * t[2, 2] - t[2, 0] * t[1, 1] * t[0, 2])
    if det > 0.0:
        inv = [[float(c) / det for c in row] for row in inv]
    return [float(row[0] * angmom[0] + row[1] * angmom[1] + row[2] * angmom[2])
            for row in inv]


# ---------------------------------------------------------------------- delete_atoms
def delete_atoms(runner: ScriptRunner, cmd: Command) -> None:
    """``delete_atoms group|region|overlap|porosity ... [compress yes|no] [mol yes|no]``."""
    runner.need_box(cmd, "Delete_atoms")
    args = cmd.args
    if not args:
        raise cmd.error("Illegal delete_atoms command")
    first = {"group": 2, "region": 2, "overlap": 4, "porosity": 4}.get(args[0])
    if first is None:
        raise cmd.error("Illegal delete_atoms command")
    if len(args) < first:
        raise cmd.error("Illegal delete_atoms command")
    kind, p = args[0], runner.p
    n_old = p.n
    if kind == "group":  # each style reads its words, then the options (DeleteAtoms::options)
        _group(runner, cmd, args[1], "delete_atoms")
    elif kind == "overlap":
        cut = cmd.to_float(args[1])
        for name in args[2:4]:
            _group(runner, cmd, name, "delete_atoms")
    else:
        if args[1] not in runner.regions:
            raise cmd.error("Could not find delete_atoms region ID")
        if kind == "porosity":
            fraction = cmd.to_float(args[2])
            seed = random_seed(cmd, args[3])  # RanMars(arg[3], true): the seed + rank 0
            if seed > 900000000:
                raise cmd.error("Invalid seed for Marsaglia random # generator")
    compress = _delete_options(cmd, args[first:])
    if kind == "group":
        doomed = runner.groups[args[1]].copy()
    elif kind == "overlap":
        doomed = _overlap(runner, cmd, cut, args[2], args[3])
    else:
        runner.need_state(f"delete_atoms {kind} {args[1]}")
        doomed = runner.regions[args[1]].match(p.x)
        if kind == "porosity":
            gen = Marsaglia(seed)  # one draw per atom in the region, in the local order
            local = runner.order.index
            doomed[local] = [bool(inside) and gen.uniform() <= fraction
                             for inside in doomed[local].tolist()]
    runner.delete_atoms(~doomed)
    n = runner.p.n
    if compress:  # the IDs 1..n in LIGGGHTS' local order
        runner.p.id[runner.order.index] = np.arange(1, n + 1)
    runner.message(f"Deleted {n_old - n} atoms, new total = {n}")


def _delete_options(cmd: Command, words: tuple[str, ...]) -> bool:
    """``compress yes|no`` (default yes) and ``mol yes|no``; returns compress."""
    compress, i = True, 0
    while i < len(words):
        if words[i] not in ("compress", "mol") or i + 1 >= len(words) or \
                words[i + 1] not in ("yes", "no"):
            raise cmd.error("Illegal delete_atoms command")
        if words[i] == "compress":
            compress = words[i + 1] == "yes"
        elif words[i + 1] == "yes":
            raise cmd.unsupported("delete_atoms ... mol yes: atom style granular has no "
                                  "molecule IDs (LIGGGHTS reads a null array there)")
        i += 2
    return compress


def _overlap(runner: ScriptRunner, cmd: Command, cut: float, g1_name: str,
             g2_name: str) -> np.ndarray:
    """``overlap CUT group1 group2`` (``DeleteAtoms::delete_overlap``).

    LIGGGHTS first moves the atoms to their processors (``Comm::exchange``: in a serial run,
    dimension after dimension, each atom outside a non-periodic box is dropped and its slot
    filled with the last atom), then goes through the atoms in order: an atom of group1 goes
    if an atom of group2 not yet deleted is closer than CUT.
    """
    runner.message("System init for delete_atoms ...")
    if runner.pair_model is None:
        raise cmd.error("Delete_atoms requires a pair style be defined")
    if any(runner.boundary[2 * d] == "p" for d in range(3)):
        raise cmd.unsupported("delete_atoms overlap with periodic boundaries is " + SUBSET)
    runner.need_state("delete_atoms overlap")
    p = runner.p
    integrated = np.zeros(p.n, bool)
    for rec in runner.fixes.values():
        if rec.style == "nve/sphere":
            integrated |= runner.groups[rec.group]
    # for integrated atoms every pair closer than this is in LIGGGHTS' neighbor list, whatever
    # the types (PairGran::init_one: the types' largest radii, without frozen/frozen pairs)
    sure = 2.0 * float(p.radius.min(initial=0.0)) * runner.neigh["cdf"] + skin(runner)
    if not integrated.all():
        raise cmd.unsupported("delete_atoms overlap with atoms outside fix nve/sphere: their "
                              "neighbor cutoff in LIGGGHTS depends on which atoms are frozen")
    if cut > sure:
        raise cmd.unsupported(f"delete_atoms overlap {cut:g}: above {sure:g} m (twice the "
                              "smallest radius plus the skin) whether LIGGGHTS' neighbor list "
                              "holds a pair depends on its per-type cutoffs, which epsd3 does "
                              "not model")
    assert runner.box_lo is not None and runner.box_hi is not None
    x = runner.p.x  # Comm::exchange: the atoms outside the box, one pass per dimension
    out = (x < runner.box_lo[:, None]) | (x >= runner.box_hi[:, None])
    runner.delete_atoms(~out.any(axis=0), tuple(out))
    x = runner.p.x
    g1, g2 = runner.groups[g1_name], runner.groups[g2_name]
    # candidates from a k-d tree with a margin, then LIGGGHTS' own test on each pair
    from scipy.spatial import cKDTree  # on first use (start-up of decks that never call it)

    pairs = cKDTree(x.T).query_pairs(cut * (1.0 + 1e-9) + 1e-300, output_type="ndarray")
    i, j = np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
    dx, dy, dz = (x[k, i] - x[k, j] for k in range(3))
    close = dx * dx + dy * dy + dz * dz < cut * cut
    i, j = i[close], j[close]
    order = np.argsort(i, kind="stable")
    i, j = i[order], j[order]
    starts = np.searchsorted(i, np.arange(x.shape[1] + 1))
    partners = np.where(g2[j], j, -1)
    doomed = np.zeros(x.shape[1], bool)
    local = runner.order.index
    for atom in local[g1[local]].tolist():  # atom after atom in the local order
        js = partners[starts[atom]:starts[atom + 1]]
        js = js[js >= 0]
        doomed[atom] = bool(js.size) and not bool(doomed[js].all())
    return doomed


COMMANDS: dict[str, Handler] = {
    "displace_atoms": displace_atoms,
    "velocity": velocity,
    "delete_atoms": delete_atoms,
}
