"""Checkpoints: the complete state of a :class:`~epsd3.dem.simulation.Simulation` in one file.

A checkpoint holds every array the next step reads: the particles (including the
forces and torques of the last step, which drive the next half-kick), the pair list
with its histories, contact flags and last-build positions, LIGGGHTS' local atom order
(:mod:`epsd3.dem.ordering`), the wall histories, the mesh walls' state (mesh nodes, node
velocities and cached geometry, candidate lists, contact slots and their histories), the step
counter, the neighbor-decision counter and the next sort step. Resuming with
``run(steps, setup=False)`` gives the same bits as the uninterrupted run. The file is a
plain ``.npz``; loading never executes code from it (``allow_pickle=False``).

Loading trusts nothing in the file: every array must be there under its name, with the
shape and dtype the simulation gives it (checked from the ``.npy`` headers before any
data is read, so a tampered header cannot make it allocate), finite, with positive
radii and masses, types of the registry, distinct ids, a permutation for the local order
and a pair list of valid indices in LIGGGHTS' order; anything else raises one
:class:`~epsd3.errors.CheckpointError` naming the file and the array, and the simulation
is left as it was.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
import zlib
from dataclasses import asdict
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from epsd3.dem.mesh_motion import motion_arrays, motion_layout, restore_motion
from epsd3.errors import CheckpointError

if TYPE_CHECKING:  # the simulation uses this module for its last good state
    from epsd3.dem.simulation import Simulation

__all__ = ["create_state_file", "load_checkpoint", "restore_state", "save_checkpoint",
           "state_arrays", "write_state"]

FORMAT = "epsd3-checkpoint-3"  # 2: the local order and the contact flags; 3: wall lists
_PARTICLE_FIELDS = ("x", "v", "omega", "force", "torque", "radius", "mass", "type", "id")
#: Flags of a file that must be new: never an existing file, never through a symlink.
_CREATE = (os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
           | getattr(os, "O_BINARY", 0))
#: Fresh names tried by :func:`create_state_file` before it gives up.
_TRIES = 1000
#: Largest ``meta`` string read, in characters (the fingerprint of 10,000 group indices
#: takes about 60,000).
_META_CHARS = 1 << 20
_F64, _I64, _BOOL = np.dtype(np.float64), np.dtype(np.int64), np.dtype(np.bool_)


def _fingerprint(sim: Simulation) -> dict:
    """What must be equal between the saving and the loading simulation."""
    return {
        "model": asdict(sim.model),
        "dt": sim.dt,
        "n": sim.particles.n,
        "dimension": sim.dimension,
        "precision": str(sim.tables.dtype),
        "neighbor": asdict(sim.neighbor),
        "walls": [repr(w) for w in sim.walls],
        "group": sim.group.tolist() if sim.group.size < 10_000 else int(sim.group.size),
        **({"motions": motions} if (motions := [repr(f) for f in sim.fixes
                                                 if f.hook == "initial_integrate"]) else {}),
    } | ({"mesh_walls": [[[m.name, m.ntri, m.material_type] for m in w.meshes]
                         for w in sim.mesh_walls]} if sim.mesh_walls else {})


def state_arrays(sim: Simulation, *, copy: bool = False) -> dict[str, np.ndarray]:
    """The complete state of ``sim`` as named arrays (copies with ``copy``), and its meta.

    What :func:`save_checkpoint` writes; :func:`write_state` writes it later, so that a
    state kept in memory (e.g. the last good state of a guarded run) can be saved
    after the simulation moved on.
    """
    p, pairs = sim.particles, sim.pairs
    arrays = {f"particles.{f}": getattr(p, f) for f in _PARTICLE_FIELDS}
    arrays.update({
        "pairs.i": pairs.i, "pairs.j": pairs.j, "pairs.history": pairs.history,
        "pairs.x_build": pairs.x_build, "pairs.flag": pairs.flag, "pairs.shift": pairs.shift,
        "particles.image": p.image, "order.index": sim.order.index,
        "counters": np.array([sim.step_count, sim.n_contacts, pairs.builds, pairs.ago,
                              sim.order.next_sort], dtype=np.int64),
    })
    for k, wall in enumerate(sim.walls):
        arrays[f"wall.{k}"] = sim.wall_history[id(wall)]
        arrays[f"wall_near.{k}"] = sim.wall_near[id(wall)]
    for k, mesh_wall in enumerate(sim.mesh_walls):
        arrays.update({f"mesh_wall.{k}.{name}": a
                       for name, a in mesh_wall.state_arrays().items()})
    if sim.domain is not None:  # a shrink-wrapped box moves
        arrays["domain.box"] = np.stack([sim.domain.lo, sim.domain.hi])
    arrays.update(motion_arrays(sim))  # moving meshes (fix move/mesh)
    if copy:
        arrays = {k: a.copy() for k, a in arrays.items()}
    meta = {"format": FORMAT, "fingerprint": _fingerprint(sim)}
    arrays["meta"] = np.array(json.dumps(meta))
    return arrays


def write_state(arrays: dict[str, np.ndarray], path: str | os.PathLike[str] | IO[bytes]
                ) -> None:
    """Write arrays from :func:`state_arrays` to ``path`` (or an open binary file) as ``.npz``.

    A file name is written as :func:`numpy.savez` does (an existing file is replaced);
    :func:`create_state_file` never replaces anything.
    """
    np.savez(path, **arrays)


def create_state_file(arrays: dict[str, np.ndarray], path: str | os.PathLike[str]) -> Path:
    """Write arrays from :func:`state_arrays` to a new file: ``path`` or a fresh variant.

    The file is created exclusively (``O_CREAT | O_EXCL | O_NOFOLLOW``) and written through
    that descriptor: an existing file or a symlink planted under the name is never opened,
    and the next free name ``STEM-1.SUFFIX``, ``STEM-2.SUFFIX``, ... is taken instead. A
    write that fails removes the partial file.

    Parameters
    ----------
    arrays : dict of str to ndarray
    path : str or os.PathLike
        The preferred file name (its folder is created if missing).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    OSError
        When the folder or the file cannot be created or written (the partial file is
        removed), or 1000 names are taken.
    """
    base = Path(path)
    base.parent.mkdir(parents=True, exist_ok=True)
    for k in range(_TRIES):
        target = base if k == 0 else base.with_name(f"{base.stem}-{k}{base.suffix}")
        try:
            fd = os.open(target, _CREATE, 0o666)
        except FileExistsError:
            continue
        try:
            with os.fdopen(fd, "wb") as fh:
                write_state(arrays, fh)
        except BaseException:
            target.unlink(missing_ok=True)  # ours: created exclusively above
            raise
        return target
    raise FileExistsError(f"{base} and {_TRIES - 1} fresh variants of its name are taken")


def save_checkpoint(sim: Simulation, path: str | os.PathLike[str]) -> None:
    """Write the complete state of ``sim`` to ``path`` (an ``.npz`` file)."""
    write_state(state_arrays(sim), path)


def load_checkpoint(sim: Simulation, path: str | os.PathLike[str]) -> None:
    """Restore the state saved by :func:`save_checkpoint` into ``sim``.

    ``sim`` must be built with the same particles count, model, time step, walls,
    neighbor settings and integrated group as the simulation that was saved.

    Raises
    ------
    CheckpointError
        An :class:`~epsd3.errors.InputError`: if the file cannot be read, is not an epsd3
        checkpoint, was written by a different set-up (the message names what differs)
        or holds an array that is missing, unexpected, of the wrong shape or dtype, or of
        invalid values (the message names the file and the array). ``sim`` is unchanged.
    """
    source = f"checkpoint {os.fspath(path)!r}"
    try:
        with zipfile.ZipFile(path) as zf:
            arrays = _read_npz(zf, sim, source)
    except CheckpointError:
        raise
    except (OSError, EOFError, zipfile.BadZipFile, ValueError, NotImplementedError,
            RuntimeError, zlib.error) as exc:
        raise CheckpointError(f"{source} cannot be read ({type(exc).__name__}: {exc}); it is "
                              f"missing, truncated or damaged: use another checkpoint"
                              ) from None
    restore_state(sim, arrays, source=source)


def restore_state(sim: Simulation, state: dict[str, np.ndarray], *,
                  source: str = "the state") -> None:
    """Put a state from :func:`state_arrays` back into ``sim`` (what loading a file does).

    E.g. ``restore_state(sim, err.state)`` with the last good state of an
    :class:`~epsd3.errors.InstabilityError`. The state is checked completely first.

    Raises
    ------
    CheckpointError
        As :func:`load_checkpoint`, naming ``source`` and the array; ``sim`` is unchanged.
    """
    state = {k: np.asarray(a) for k, a in state.items()}
    _check_meta(state.get("meta"), sim, source)
    _check_layout({k: (a.shape, a.dtype) for k, a in state.items()}, sim, source)
    _check_values(state, sim, source)
    p, pairs = sim.particles, sim.pairs
    for f in _PARTICLE_FIELDS:
        getattr(p, f)[...] = state[f"particles.{f}"]
    pairs.i, pairs.j = state["pairs.i"].copy(), state["pairs.j"].copy()
    pairs.history, pairs.x_build = state["pairs.history"].copy(), state["pairs.x_build"].copy()
    pairs.flag, sim.order.index = state["pairs.flag"].copy(), state["order.index"].copy()
    p.image[...] = state["particles.image"]
    if sim.domain is not None:
        sim.domain.lo[...], sim.domain.hi[...] = state["domain.box"]
        pairs.prd = sim.domain.prd
    pairs.shift = state["pairs.shift"].copy()
    pairs.index_ghosts(p.n)
    sim.step_count, sim.n_contacts, pairs.builds, pairs.ago, sim.order.next_sort = (
        int(c) for c in state["counters"])
    for k, wall in enumerate(sim.walls):
        sim.wall_history[id(wall)][...] = state[f"wall.{k}"]
        sim.wall_near[id(wall)] = state[f"wall_near.{k}"].copy()
    sim._index_walls()
    restore_motion(sim, state)
    for k, mesh_wall in enumerate(sim.mesh_walls):
        mesh_wall.restore(_mesh_part(state, k))


# ----------------------------------------------------------------------------- checks
def _mesh_part(state: dict, k: int) -> dict:
    """The entries of mesh wall ``k`` in a state (or its layout), without their prefix."""
    prefix = f"mesh_wall.{k}."
    return {name.removeprefix(prefix): a for name, a in state.items() if name.startswith(prefix)}


def _layout(sim: Simulation, m: int, found: dict | None = None
            ) -> dict[str, tuple[tuple[tuple[int, ...], ...], np.dtype]]:
    """Every array of a state of ``sim`` with ``m`` listed pairs: allowed shapes, dtype (the
    mesh walls' contact counts read from the shapes ``found``, within their bounds)."""
    n, h = sim.particles.n, sim.model.history_width
    spec: dict[str, tuple[tuple[tuple[int, ...], ...], np.dtype]] = {
        f"particles.{f}": (((3, n),), _F64) for f in ("x", "v", "omega", "force", "torque")}
    spec.update({"particles.radius": (((n,),), _F64), "particles.mass": (((n,),), _F64),
                 "particles.type": (((n,),), _I64), "particles.id": (((n,),), _I64),
                 "pairs.i": (((m,),), _I64), "pairs.j": (((m,),), _I64),
                 "pairs.history": (((h, m),), _F64),
                 "pairs.x_build": (((3, n), (3, 0)), _F64),  # (3, 0) before the first build
                 "pairs.flag": (((m,),), _BOOL), "pairs.shift": (((3, m),), _I64),
                 "particles.image": (((3, n),), _I64), "order.index": (((n,),), _I64),
                 "counters": (((5,),), _I64)})
    if sim.domain is not None:
        spec["domain.box"] = (((2, 3),), _F64)
    for k in range(len(sim.walls)):
        spec[f"wall.{k}"] = (((h, n),), _F64)
        spec[f"wall_near.{k}"] = (((n,),), _BOOL)
    spec.update(motion_layout(sim))
    for k, mesh_wall in enumerate(sim.mesh_walls):
        spec.update({f"mesh_wall.{k}.{name}": v for name, v in mesh_wall.layout(
            _mesh_part(found or {}, k), n, h).items()})
    return spec


def _check_layout(found: dict[str, tuple[tuple[int, ...], np.dtype]], sim: Simulation,
                  source: str) -> None:
    """Names, shapes and dtypes of a state (``meta`` is checked by :func:`_check_meta`)."""
    pair_shape = tuple(found.get("pairs.i", ((0,), _I64))[0])
    n = sim.particles.n
    if len(pair_shape) != 1 or pair_shape[0] > n * (n - 1) // 2:
        raise CheckpointError(f"{source}: `pairs.i` has shape {tuple(pair_shape)}, expected "
                              f"(m,) with at most {n * (n - 1) // 2} pairs of {n} particles; "
                              f"the file is damaged or was changed: use another checkpoint")
    spec = _layout(sim, pair_shape[0], found)
    missing = [k for k in spec if k not in found]
    extra = [k for k in found if k not in spec and k != "meta"]
    if missing or extra:
        what = "; ".join(s for s in (f"missing {', '.join(f'`{k}`' for k in missing)}"
                                     if missing else "",
                                     f"unexpected {', '.join(f'`{k}`' for k in extra)}"
                                     if extra else "") if s)
        raise CheckpointError(f"{source}: {what}; it was not written by this simulation's "
                              f"set-up or was changed: use another checkpoint")
    for name, (shapes, dtype) in spec.items():
        shape, got = found[name]
        if tuple(shape) not in shapes or got != dtype:
            raise CheckpointError(
                f"{source}: `{name}` has shape {tuple(shape)} and dtype {got}, expected "
                f"shape {' or '.join(str(s) for s in shapes)} and dtype {dtype} (for "
                f"{sim.particles.n} particles); the file is damaged or was changed: use "
                f"another checkpoint")


def _check_meta(meta: np.ndarray | None, sim: Simulation, source: str) -> None:
    """The format and the fingerprint of the saving simulation."""
    try:
        info = json.loads(str(meta)) if meta is not None and np.ndim(meta) == 0 else None
    except ValueError:
        info = None
    if not isinstance(info, dict) or not isinstance(info.get("fingerprint"), dict):
        raise CheckpointError(f"{source} is not an epsd3 checkpoint (no valid `meta`); "
                              f"write one with epsd3.dem.checkpoint.save_checkpoint")
    if info.get("format") != FORMAT:
        raise CheckpointError(f"{source}: unknown checkpoint format {info.get('format')!r} "
                              f"(this epsd3 reads {FORMAT})")
    saved, here = info["fingerprint"], json.loads(json.dumps(_fingerprint(sim)))
    differ = [k for k in here if saved.get(k) != here[k]]
    if differ:
        raise CheckpointError(f"{source}: the checkpoint was written by a different set-up "
                              f"({', '.join(differ)} differ); build the Simulation as it was "
                              f"when saved")


def _check_values(state: dict[str, np.ndarray], sim: Simulation, source: str) -> None:
    """Finite floats, positive radii and masses, valid types, ids, pairs and counters."""
    n = sim.particles.n
    ntypes = sim.tables.ntypes

    def refuse(name: str, bad: np.ndarray, what: str, unit: str = "particle index") -> None:
        idx = np.flatnonzero(bad.any(axis=tuple(range(bad.ndim - 1))))
        if idx.size:
            raise CheckpointError(f"{source}: `{name}` {what} at {unit} {int(idx[0])}"
                                  f"{f' ({idx.size} in all)' if idx.size > 1 else ''}; the "
                                  f"file is damaged or was changed: use another checkpoint")

    for name, a in state.items():
        if a.dtype == _F64:
            unit = "pair" if name == "pairs.history" else "particle index"
            refuse(name, ~np.isfinite(a), "holds NaN or inf", unit)
    for name in ("particles.radius", "particles.mass"):
        refuse(name, ~(state[name] > 0), "is not positive")
    types, ids = state["particles.type"], state["particles.id"]
    refuse("particles.type", (types < 1) | (types > ntypes),
           f"is not an atom type of the registry (1..{ntypes})")
    refuse("particles.id", ids < 1, "is below 1")
    order = np.argsort(ids, kind="stable")
    twice = np.zeros(n, bool)
    twice[order[1:]] = ids[order[1:]] == ids[order[:-1]]
    refuse("particles.id", twice, "repeats an id")
    local = state["order.index"]
    refuse("order.index", ~np.isin(np.arange(n), local),
           "is not a permutation of the particles (one is missing)")
    i, j = state["pairs.i"], state["pairs.j"]
    refuse("pairs.i", (i < 0) | (i >= n), f"is not a particle index (0..{n - 1})", "pair")
    refuse("pairs.j", (j < 0) | (j >= n), f"is not a particle index (0..{n - 1})", "pair")
    pos = np.empty(n, np.int64)
    pos[local] = np.arange(n)
    pi, pj = pos[np.clip(i, 0, n - 1)], pos[np.clip(j, 0, n - 1)]
    local_pair = ~state["pairs.shift"].any(axis=0)  # a ghost j comes after every atom
    refuse("pairs.i", ((pi >= pj) & local_pair) | (np.diff(pi, prepend=0) < 0),
           "breaks the order of the pair list (i before j in the local order, pairs grouped "
           "by i in local order)", "pair")
    for k, mesh_wall in enumerate(sim.mesh_walls):
        wrong = mesh_wall.check_state(_mesh_part(state, k))
        if wrong is not None:
            raise CheckpointError(f"{source}: mesh wall {k}: {wrong}; the file is damaged or "
                                  f"was changed: use another checkpoint")
    refuse("counters", state["counters"] < 0, "is negative (step, contacts, builds, "
           "steps since the build, next sort)", "entry")


def _read_npz(zf: zipfile.ZipFile, sim: Simulation, source: str) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` archive, their headers checked before their data is read."""
    headers = {}
    for info in zf.infolist():
        with zf.open(info) as fh:
            headers[info.filename.removesuffix(".npy")] = _read_header(fh, info.file_size)
    if "meta" not in headers:
        raise CheckpointError(f"{source} is not an epsd3 checkpoint (no `meta`); write one "
                              f"with epsd3.dem.checkpoint.save_checkpoint")
    shape, dtype = headers["meta"][:2]
    if shape != () or dtype.kind != "U" or dtype.itemsize > 4 * _META_CHARS:
        raise CheckpointError(f"{source} is not an epsd3 checkpoint (`meta` is not a string)")
    _check_meta(_read_member(zf, "meta", source), sim, source)
    _check_layout({k: h[:2] for k, h in headers.items()}, sim, source)
    return {k: _read_member(zf, k, source) for k in headers}


def _read_header(fh: IO[bytes], size: int) -> tuple[tuple[int, ...], np.dtype, bool, int]:
    """Shape, dtype, Fortran order and data bytes of the ``.npy`` member ``fh`` of ``size``
    bytes, leaving ``fh`` at the start of the data."""
    version = np.lib.format.read_magic(fh)
    read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
            else np.lib.format.read_array_header_2_0)
    shape, fortran, dtype = read(fh)
    return shape, dtype, fortran, size - fh.tell()


def _read_member(zf: zipfile.ZipFile, name: str, source: str) -> np.ndarray:
    """One array whose header was checked: exactly the bytes its shape needs, to the end of
    the member (so that the archive's CRC is checked)."""
    info = zf.getinfo(name + ".npy")
    with zf.open(info) as fh:
        shape, dtype, fortran, size = _read_header(fh, info.file_size)
        nbytes = math.prod(shape) * dtype.itemsize
        if size != nbytes:
            raise CheckpointError(f"{source}: `{name}` holds {size} bytes of data, its header "
                                  f"says {nbytes}; the file is truncated or damaged: use "
                                  f"another checkpoint")
        data = fh.read(size)
        if len(data) != size or fh.read(1):
            raise CheckpointError(f"{source}: `{name}` is truncated: use another checkpoint")
    a = np.frombuffer(data, dtype=dtype)
    return a.reshape(shape, order="F" if fortran else "C").copy()
