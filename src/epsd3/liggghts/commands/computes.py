"""Computes: ``compute`` and ``uncompute``, one row of :data:`COMPUTE_STYLES` per style.

Mirrors LIGGGHTS 3.8.0's ``Modify::add_compute`` (``src/modify.cpp``) and the styles epsd3
provides: ``erotate/sphere`` (``src/compute_erotate_sphere.cpp``), ``ke``
(``src/compute_ke.cpp``), ``contact/atom`` (``src/compute_contact_atom.cpp``, with ``skin``),
``reduce`` (``src/compute_reduce.cpp``: ``sum min max ave`` of ``x ... fz``, ``c_ID`` of a
contact/atom compute and atom-style ``v_name``) and ``pair/gran/local``
(``src/compute_pair_gran_local.cpp``, the per-contact rows that ``dump local`` writes).
Sums run in index order as LIGGGHTS' serial loops add them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from epsd3.dem.neighbors import find_pairs
from epsd3.lexer import Command
from epsd3.liggghts.commands.common import (
    BIG,
    REF,
    SUBSET,
    Handler,
    csum,
    find_style,
    id_group_style,
)

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

#: The index of a value: None (the scalar or per-atom vector), ``[i]`` or ``[i][j]``.
Index = int | tuple[int, int] | None


@dataclass
class ComputeRecord:
    """A compute as the script defined it: ``compute ID group style words``."""

    compute_id: str
    group: str
    style: str
    cmd: Command
    data: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ComputeStyle:
    """What the runner does with one compute style.

    Attributes
    ----------
    define : callable
        ``define(runner, rec, words)`` at ``compute``: check the words after the style and
        keep what the values need in ``rec.data``.
    value : callable or None
        ``value(runner, rec, mask, index)``: the value now (``mask``: the group's atoms).
        None for a compute of local data only.
    scalar : callable
        ``scalar(rec)``: whether ``c_ID`` is a global scalar (thermo takes it).
    vector : callable
        ``vector(rec)``: the length of the global vector ``c_ID[i]`` (0: none).
    extensive : callable
        ``extensive(rec)``: whether ``thermo_modify norm yes`` divides it by the atom count.
    per_atom : bool
        Whether ``c_ID`` is a per-atom vector (``dump custom``, ``compute reduce``).
    local : callable or None
        ``local(runner, rec) -> ndarray (rows, columns)``: the local rows ``dump local``
        writes; None for a compute without local data.
    local_width : callable or None
        ``local_width(runner, rec)``: the number of local columns, as ``dump local`` checks
        ``c_ID[N]``.
    """

    define: Callable[[ScriptRunner, ComputeRecord, Sequence[str]], None]
    value: Callable[[ScriptRunner, ComputeRecord, np.ndarray, Index],
                    float | np.ndarray] | None = None
    scalar: Callable[[ComputeRecord], bool] = lambda rec: False
    vector: Callable[[ComputeRecord], int] = lambda rec: 0
    extensive: Callable[[ComputeRecord], bool] = lambda rec: False
    per_atom: bool = False
    local: Callable[[ScriptRunner, ComputeRecord], np.ndarray] | None = None
    local_width: Callable[[ScriptRunner, ComputeRecord], int] | None = None


# ----------------------------------------------------------------------------- energies
def _define_energy(runner: ScriptRunner, rec: ComputeRecord, words: Sequence[str]) -> None:
    if words:
        raise rec.cmd.error(f"Illegal compute {rec.style} command")


def _erotate_sphere(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray,
                    index: Index) -> float:
    """Rotational kinetic energy of the group (J): ``sum 0.4 m r^2 w^2 / 2``."""
    p = runner.p
    w = p.omega
    e = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * p.radius * p.radius * p.mass
    return csum(e[mask]) * (0.5 * 0.4)


def _ke(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray, index: Index) -> float:
    """Translational kinetic energy of the group (J): ``sum m v^2 / 2``."""
    p = runner.p
    v = p.v
    e = p.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return csum(e[mask]) * 0.5


# ----------------------------------------------------------------------------- temp
#: LIGGGHTS' ``force->boltz`` and ``force->mvv2e`` by unit style (``Update::set_units``).
_BOLTZ_MVV2E = {"si": (1.3806504e-23, 1.0), "cgs": (1.3806504e-16, 1.0)}
#: The computes every LIGGGHTS run has (``Output::Output``): ID -> style.
THERMO_COMPUTES = {"thermo_temp": "temp", "thermo_kin_eng": "ke"}


def _define_temp(runner: ScriptRunner, rec: ComputeRecord, words: Sequence[str]) -> None:
    if words:
        raise rec.cmd.error("Illegal compute temp command")
    rec.data.setdefault("extra", None)  # None: the dimension (Compute::Compute)
    rec.data.setdefault("dynamic", False)
    rec.data["tfactor"] = 0.0


def _dof_factor(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray) -> float:
    """``ComputeTemp::dof_compute``: ``mvv2e / (dof boltz)``, 0 when dof <= 0.

    dof is the dimension times the group's atoms, less ``extra`` (the dimension by
    default); the fixes epsd3 runs remove no degrees of freedom.
    """
    extra = rec.data["extra"]
    dof = float(runner.dimension * int(mask.sum()))
    dof -= float(runner.dimension if extra is None else extra)
    boltz, mvv2e = _BOLTZ_MVV2E.get(runner.units, (1.0, 1.0))
    return mvv2e / (dof * boltz) if dof > 0.0 else 0.0


def _temp(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray, index: Index) -> float:
    """``ComputeTemp::compute_scalar`` (K): ``sum m v^2`` times the dof factor, which is
    the one of the run's setup unless ``compute_modify ID dynamic yes`` (then now's)."""
    if index is not None:
        raise KeyError(rec.compute_id)  # the kinetic tensor is outside the subset
    p = runner.p
    v = p.v
    t = csum(((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * p.mass)[mask])
    factor = _dof_factor(runner, rec, mask) if rec.data["dynamic"] else rec.data["tfactor"]
    return t * factor


def setup(runner: ScriptRunner) -> None:
    """``Compute::setup`` at a run's setup: the temperature computes count their dof."""
    for rec in all_computes(runner).values():
        if rec.style == "temp":
            mask = runner.groups.get(rec.group, np.ones(runner.p.n, bool))
            rec.data["tfactor"] = _dof_factor(runner, rec, mask)


# ----------------------------------------------------------------------------- contact/atom
def _define_contact_atom(runner: ScriptRunner, rec: ComputeRecord,
                         words: Sequence[str]) -> None:
    skin = 0.0
    if words:
        if len(words) != 2 or words[0] != "skin":
            raise rec.cmd.error("Illegal compute contact/atom command, expecting "
                                "keyword 'skin'")
        skin = rec.cmd.to_float(words[1])
    rec.data["skin"] = skin


def _contact_atom(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray,
                  index: Index) -> np.ndarray:
    """Touching pairs (``r <= R_i + R_j + skin``) per atom, pairs with ``i`` in the group."""
    p = runner.p
    out = np.zeros(p.n)
    pairs = _current_pairs(runner)
    if pairs is None or pairs[0].size == 0:
        return out
    i, j = pairs
    d = p.x[:, i] - p.x[:, j]
    rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    radsum = p.radius[i] + p.radius[j] + rec.data["skin"]
    touch = (rsq <= radsum * radsum) & mask[i]
    out += np.bincount(i[touch], minlength=p.n) + np.bincount(j[touch], minlength=p.n)
    return out


def _current_pairs(runner: ScriptRunner) -> tuple[np.ndarray, np.ndarray] | None:
    """The neighbor pairs now (the run's list; between runs a fresh search)."""
    if runner.sim is not None and runner.window is not None:
        return runner.sim.pairs.i, runner.sim.pairs.j
    if runner.p.n < 2:
        return None
    return find_pairs(runner.p.x, runner.p.radius, runner.skin or 0.0)


# ----------------------------------------------------------------------------- reduce
def _define_reduce(runner: ScriptRunner, rec: ComputeRecord, words: Sequence[str]) -> None:
    cmd = rec.cmd
    if len(words) < 2 or words[0] not in ("sum", "min", "max", "ave"):
        raise cmd.error("Illegal compute reduce command")
    inputs = []
    for w in words[1:]:
        if w in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"):
            inputs.append(("atom", w, 0))
            continue
        m = REF.match(w)
        if m is None:
            raise cmd.unsupported(f"compute reduce input {w!r} is {SUBSET} (x y z vx vy "
                                  "vz fx fy fz c_ID v_name)")
        kind, ref, idx = m.group(1), m.group(2), int(m.group(3) or 0)
        if kind == "f":
            raise cmd.unsupported("compute reduce of a fix is " + SUBSET)
        if kind == "c":
            other = runner.computes.get(ref)
            if other is None:
                raise cmd.error("Compute ID for compute reduce does not exist")
            if not COMPUTE_STYLES[other.style].per_atom or idx:
                raise cmd.error("Compute reduce compute does not calculate a per-atom "
                                "vector")
        elif ref not in runner.variables or runner.variables.style(ref) != "atom":
            raise cmd.error("Compute reduce variable is not atom-style variable")
        inputs.append((kind, ref, idx))
    rec.data["mode"], rec.data["inputs"] = words[0], inputs


def _reduce(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray,
            index: Index) -> float:
    """One reduced input (the only one, or ``[index]``)."""
    values = [_reduce_one(runner, rec, mask, inp) for inp in rec.data["inputs"]]
    if index is None:
        if len(values) != 1:
            raise KeyError(rec.compute_id)
        return values[0]
    if isinstance(index, tuple) or not 1 <= index <= len(values):
        raise KeyError(rec.compute_id)
    return values[index - 1]


def _reduce_one(runner: ScriptRunner, rec: ComputeRecord, mask: np.ndarray,
                inp: tuple[str, str, int]) -> float:
    kind, ref, _ = inp
    if kind == "atom":
        vals = runner.atom_vector(ref)
    elif kind == "c":
        vals = np.asarray(value(runner, runner.computes[ref], None))
    else:
        vals = np.asarray(runner.variables.evaluate(ref, runner))
    vals = np.asarray(vals, dtype=np.float64)[mask]
    mode = rec.data["mode"]
    if mode == "sum":
        return csum(vals)
    if mode == "ave":
        return csum(vals) / vals.size if vals.size else 0.0
    if mode == "min":
        return float(min(vals.min(), BIG)) if vals.size else BIG
    return float(max(vals.max(), -BIG)) if vals.size else -BIG


# ----------------------------------------------------------------------------- pair/gran/local
#: ``compute pair/gran/local`` keywords in the order of its columns.
PAIR_LOCAL_KEYS = ("pos", "vel", "id", "force", "force_normal", "force_tangential", "torque",
                   "torque_normal", "torque_tangential", "history", "contactArea", "delta",
                   "contactPoint")
#: Columns of each keyword but ``history`` (whose width is the contact model's).
PAIR_LOCAL_WIDTHS = {"pos": 6, "vel": 6, "id": 3, "force": 3, "force_normal": 3,
                     "force_tangential": 3, "torque": 3, "torque_normal": 3,
                     "torque_tangential": 3, "contactArea": 1, "delta": 1, "contactPoint": 3}


def pair_local_columns(keys: Sequence[str], history_width: int) -> int:
    """Number of columns of a ``compute pair/gran/local`` with these keywords."""
    return sum(history_width if k == "history" else PAIR_LOCAL_WIDTHS[k] for k in keys)


def _define_pair_local(runner: ScriptRunner, rec: ComputeRecord,
                       words: Sequence[str]) -> None:
    cmd = rec.cmd
    if runner.step > 0:
        raise cmd.error(f"Compute pair/gran/local (id {rec.compute_id}): Need to define this "
                        "compute before first run")
    if any(c.style == "pair/gran/local" for c in runner.computes.values()):
        raise cmd.error("only one compute pair/gran/local is allowed per pair style")
    if not words:
        rec.data["keys"] = ("pos", "vel", "id", "force", "torque", "history", "contactArea")
        return
    for w in words:
        if w in ("heatFlux", "ms_id", "verbose"):
            raise cmd.unsupported(f"compute pair/gran/local keyword {w!r} is {SUBSET}")
        if w not in PAIR_LOCAL_KEYS:
            raise cmd.error("Compute pair/gran/local: illegal/unrecognized keyword "
                            f"{w!r}")
    rec.data["keys"] = tuple(k for k in PAIR_LOCAL_KEYS if k in words)


def pair_local(runner: ScriptRunner, rec: ComputeRecord) -> np.ndarray:
    """``compute pair/gran/local`` rows (entries, columns), re-evaluated now."""
    sim = runner.sim
    keys = rec.data["keys"]
    hw = runner.pair_model.history_width if runner.pair_model is not None else 0
    ncol = pair_local_columns(keys, hw)
    if sim is None or sim.pairs.i.size == 0:
        return np.zeros((0, ncol))
    got = sim.pair_contacts()
    mask = runner.groups.get(rec.group, np.ones(runner.p.n, bool))
    keep = mask[got["i"]] & mask[got["j"]]
    x_i, x_j = got["x_i"][:, keep], got["x_j"][:, keep]
    f, tq = got["force"][:, keep], got["torque"][:, keep]
    cols: list[np.ndarray] = []
    for k in keys:
        if k == "pos":  # remapped into the box, as ComputePairGranLocal::add_pair does
            dom = runner.domain
            cols += [x_i, x_j] if dom is None else [dom.remap(x_i), dom.remap(x_j)]
        elif k == "vel":
            cols += [got["v_i"][:, keep], got["v_j"][:, keep]]
        elif k == "id":
            cols.append(np.stack([got["id_i"][keep].astype(np.float64),
                                  got["id_j"][keep].astype(np.float64),
                                  got["periodic"][keep].astype(np.float64)]))
        elif k == "force":
            cols.append(f)
        elif k == "torque":
            cols.append(tq)
        elif k in ("force_normal", "force_tangential", "torque_normal", "torque_tangential"):
            nrm = x_j - x_i
            norm = np.sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2])
            inv = np.where(norm == 0.0, 0.0, 1.0 / np.where(norm == 0.0, 1.0, norm))
            nrm = nrm * inv
            vec = f if k.startswith("force") else tq
            mag = vec[0] * nrm[0] + vec[1] * nrm[1] + vec[2] * nrm[2]
            normal = nrm * mag
            cols.append(normal if k.endswith("normal") else vec - normal)
        elif k == "history":
            cols.append(got["history"][:, keep])
        elif k == "contactArea":
            cols.append(got["contact_area"][keep][None])
        elif k == "delta":
            cols.append(got["delta"][keep][None])
        else:  # contactPoint
            ri, rj = runner.p.radius[got["i"][keep]], runner.p.radius[got["j"][keep]]
            cols.append((x_i * rj + x_j * ri) / (ri + rj))
    return np.concatenate(cols, axis=0).T if cols else np.zeros((0, ncol))


def _pair_local_width(runner: ScriptRunner, rec: ComputeRecord) -> int:
    """Columns ``dump local`` may read (history of width 6 before any pair style)."""
    hw = runner.pair_model.history_width if runner.pair_model is not None else 6
    return pair_local_columns(rec.data["keys"], hw)


def _always(rec: ComputeRecord) -> bool:
    return True


#: Compute style -> what the runner does with it.
COMPUTE_STYLES: dict[str, ComputeStyle] = {
    "erotate/sphere": ComputeStyle(_define_energy, _erotate_sphere, scalar=_always,
                                   extensive=_always),
    "ke": ComputeStyle(_define_energy, _ke, scalar=_always, extensive=_always),
    "temp": ComputeStyle(_define_temp, _temp, scalar=_always),
    "contact/atom": ComputeStyle(_define_contact_atom, _contact_atom, per_atom=True),
    "reduce": ComputeStyle(_define_reduce, _reduce,
                           scalar=lambda rec: len(rec.data["inputs"]) == 1,
                           vector=lambda rec: len(rec.data["inputs"]),
                           extensive=lambda rec: rec.data["mode"] == "sum"),
    "pair/gran/local": ComputeStyle(_define_pair_local, local=pair_local,
                                    local_width=_pair_local_width),
}


def style_of(rec: ComputeRecord) -> ComputeStyle:
    """The :data:`COMPUTE_STYLES` row of a compute: what it offers thermo and dumps."""
    return COMPUTE_STYLES[rec.style]


def value(runner: ScriptRunner, rec: ComputeRecord, index: Index) -> float | np.ndarray:
    """``c_ID`` or ``c_ID[index]`` now; KeyError if the compute has no such value."""
    style = COMPUTE_STYLES[rec.style]
    if style.value is None or (index is not None and style.vector(rec) == 0):
        raise KeyError(rec.compute_id)
    mask = runner.groups.get(rec.group, np.ones(runner.p.n, bool))
    return style.value(runner, rec, mask, index)


def all_computes(runner: ScriptRunner) -> dict[str, ComputeRecord]:
    """The script's computes and the two every LIGGGHTS run has (:data:`THERMO_COMPUTES`),
    which are made the first time they are asked for."""
    for cid, style in THERMO_COMPUTES.items():
        if cid not in runner.computes:
            cmd = Command("compute", (cid, "all", style), 0, f"compute {cid} all {style}",
                          runner.name)
            rec = ComputeRecord(cid, "all", style, cmd)
            COMPUTE_STYLES[style].define(runner, rec, ())
            runner.computes[cid] = rec
    return runner.computes


def find(runner: ScriptRunner, compute_id: str) -> ComputeRecord | None:
    """The compute ``compute_id`` (a :data:`THERMO_COMPUTES` one included), or None."""
    return all_computes(runner).get(compute_id)


# ----------------------------------------------------------------------------- commands
def compute(runner: ScriptRunner, cmd: Command) -> None:
    """``compute ID group style words`` of :data:`COMPUTE_STYLES`."""
    if len(cmd.args) < 3:
        raise cmd.error("Illegal compute command")
    cid, group, style = id_group_style(runner, cmd, "Compute")
    if find(runner, cid) is not None:
        raise cmd.error("Reuse of compute ID")
    kind = find_style(COMPUTE_STYLES, cmd, style)
    rec = ComputeRecord(cid, group, style, cmd)
    kind.define(runner, rec, cmd.args[3:])
    runner.computes[cid] = rec


def uncompute(runner: ScriptRunner, cmd: Command) -> None:
    """``uncompute ID``."""
    if len(cmd.args) != 1 or cmd.args[0] not in runner.computes:
        raise cmd.error("Could not find compute ID to delete")
    del runner.computes[cmd.args[0]]


def compute_modify(runner: ScriptRunner, cmd: Command) -> None:
    """``compute_modify ID extra N|dynamic yes|no|thermo yes|no ...``
    (``Modify::modify_compute``, ``Compute::modify_params``): ``extra`` and ``dynamic``
    change the dof of a temperature compute, ``thermo`` nothing epsd3 computes."""
    if len(cmd.args) < 2:
        raise cmd.error("Illegal compute_modify command")
    rec = find(runner, cmd.args[0])
    if rec is None:
        raise cmd.error("Could not find compute_modify ID")
    if rec.compute_id == "thermo_temp":
        runner.message("WARNING: Changing thermo_temp compute object. This object is "
                       "deprecated and will be removed in the future.")
    words, i, changes = cmd.args[1:], 0, {}
    while i < len(words):
        key = words[i]
        if key not in ("extra", "dynamic", "thermo") or i + 2 > len(words):
            raise cmd.error("Illegal compute_modify command")
        value = words[i + 1]
        if key == "extra":
            changes["extra"] = cmd.to_int(value)  # force->inumeric
        elif value not in ("yes", "no"):
            raise cmd.error("Illegal compute_modify command")
        elif key == "dynamic":
            changes["dynamic"] = value == "yes"
        i += 2
    if rec.style == "temp":  # the other styles keep the values but do not read them
        rec.data.update(changes)


COMMANDS: dict[str, Handler] = {"compute": compute, "uncompute": uncompute,
                                "compute_modify": compute_modify}
