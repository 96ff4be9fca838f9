"""A scene built in Python as a LIGGGHTS 3.8.0 deck: an input script and a ``read_data`` file.

:func:`write_deck` writes ``in.NAME`` and ``data.NAME`` for a fresh
:class:`~epsd3.dem.simulation.Simulation` (one that was not set up or run), so that ``epsd3
run in.NAME`` reproduces ``sim.run(steps, record_every=...)`` bit for bit and LIGGGHTS runs
the same script unchanged. What it writes, and why each piece has the bits of the Python run:

- the particles as a granular data file (``id type diameter density x y z``, and the
  ``Velocities`` section), 17 significant digits, in the simulation's local order. LIGGGHTS
  computes the mass from the density (``AtomVecSphere::data_atom``: ``4.0*MY_PI/3.0 *
  r*r*r * density``, ``MY_PI * r*r * density`` in 2D, the order of
  :func:`~epsd3.dem.particles.mass_from_density`), so the density written is one whose mass
  is the particle's mass to the bit; a mass that no density gives (possible for a mass
  given directly) is set afterwards with ``set atom ID mass M``;
- the registry's ``fix property/global`` lines
  (:func:`~epsd3.material.liggghts_text.registry_to_text` with LIGGGHTS' names:
  ``rollingStiffness``);
- the contact model's keywords and LIGGGHTS' own options (``limitForce``,
  ``tangential_damping``, ``torsionTorque``) for ``pair_style gran`` and every
  ``fix wall/gran``;
- the fixes in the simulation's order (LIGGGHTS calls them in script order): ``gravity``,
  primitive plane and cylinder walls (with ``shear``), mesh walls at rest (each mesh an
  ASCII STL file next to the script, 17 digits, ``fix mesh/surface`` and ``fix wall/gran
  ... mesh``), constant ``addforce``, ``enforce2d``; groups as ``group NAME id ...``; then
  ``fix nve/sphere`` on the integrated particles;
- the box and boundary of the simulation's :class:`~epsd3.dem.domain.Domain` and
  ``atom_modify sort`` of its :class:`~epsd3.dem.ordering.LocalOrder`. A simulation
  without a domain lives in open space with one neighbor bin and never sorts: the deck
  then has a shrink-wrapped box around the atoms and meshes (no atom is ever lost),
  ``neighbor SKIN nsq`` (the pairs ``i < j`` in local order, one bin; ``bin`` with mesh
  walls, which LIGGGHTS wants, for at most two particles) and ``atom_modify sort 0 0.0``;
- ``neighbor``/``neigh_modify`` of its :class:`~epsd3.dem.neighbors.NeighborSettings`,
  ``timestep``, and a ``dump custom`` of ``id x y z vx vy vz omegax omegay omegaz fx fy fz
  tqx tqy tqz`` (``%.17g``, sorted by id) at the steps ``Simulation.run`` records: the setup
  (step 0, which LIGGGHTS dumps at its setup), every ``record_every``-th step and the last.

What has no LIGGGHTS equivalent is refused with :class:`~epsd3.errors.InputError` naming the
piece: a callable ``AddForce``, a general plane, the energy ledger, float32 contact laws, an
ensemble's stacked tables, epsd3's own model options and neighbor deviations, moving meshes
and mesh walls on a group, fixes of any other kind, and a simulation that was already set up
(its contact histories have no place in a data file).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from epsd3.dem.fixes import AddForce, Enforce2D, Gravity
from epsd3.dem.mesh import DEFAULT_CURVATURE, DEFAULT_PRECISION, TriangleMesh
from epsd3.dem.mesh_wall import MeshWall
from epsd3.dem.model import ContactModel, MaterialTables
from epsd3.dem.particles import mass_from_density
from epsd3.dem.simulation import Simulation
from epsd3.dem.walls import CylinderWall, PlaneWall
from epsd3.errors import InputError, PropertyError
from epsd3.laws.options import OPTIONS
from epsd3.liggghts.commands.write_data import format_data
from epsd3.material.liggghts_text import registry_to_text
from epsd3.material.properties import PropertyRegistry

__all__ = ["DUMP_COLUMNS", "DeckFiles", "write_deck"]

#: The per-atom columns of the trajectory dump, after ``id`` (the arrays of a
#: :class:`~epsd3.dem.simulation.Trajectory`).
DUMP_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "fx", "fy",
                "fz", "tqx", "tqy", "tqz")
#: LIGGGHTS' own model options in the order its decks write them (normal model, rolling).
_LIGGGHTS_OPTION_ORDER = ("limit_force", "tangential_damping", "torsion_torque")
#: ``group NAME id ...`` ids per line.
_IDS_PER_LINE = 50
#: ``MAX_GROUP`` of LIGGGHTS' ``src/group.cpp`` (``all`` is one of them).
_MAX_GROUPS = 32
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")


@dataclass(frozen=True)
class DeckFiles:
    """The files of a deck written by :func:`write_deck`.

    Attributes
    ----------
    script : pathlib.Path
        The input script ``in.NAME``.
    data : pathlib.Path
        Its ``read_data`` file ``data.NAME``.
    dumps : dict of str to pathlib.Path
        ``"traj"``: the trajectory dump the script makes LIGGGHTS (or ``epsd3 run``) write,
        in the script's folder.
    meshes : tuple of pathlib.Path
        The ASCII STL file of each mesh of the mesh walls, next to the script.
    """

    script: Path
    data: Path
    dumps: dict[str, Path]
    meshes: tuple[Path, ...] = ()


def write_deck(sim: Simulation, folder: str | os.PathLike[str], *, steps: int,
               record_every: int = 1, name: str = "scene") -> DeckFiles:
    """Write ``sim`` as a LIGGGHTS deck that runs ``steps`` steps, dumping every
    ``record_every``-th (see the module notes for what is written and why).

    Parameters
    ----------
    sim : Simulation
        A fresh scene (not set up, not run): e.g. one of :mod:`epsd3.analysis.scenes`.
    folder : str or path-like
        Where the deck goes (made if missing); the dumps are written there when it runs.
    steps : int
        The ``run`` (>= 0).
    record_every : int, default 1
        Dump every k-th step, and the setup and last step, as
        ``sim.run(steps, record_every=k)`` records them.
    name : str, default "scene"
        The deck's name: ``in.NAME``, ``data.NAME``, ``dump.NAME``.

    Returns
    -------
    DeckFiles

    Raises
    ------
    InputError
        For bad arguments, and for a piece of the scene that a LIGGGHTS script cannot say,
        naming it and why (nothing is written then).
    """
    if isinstance(steps, bool) or not isinstance(steps, int | np.integer) or steps < 0:
        raise InputError(f"`steps` must be an int >= 0, got {steps!r}")
    if (isinstance(record_every, bool) or not isinstance(record_every, int | np.integer)
            or record_every < 1):
        raise InputError(f"`record_every` must be an int >= 1, got {record_every!r}")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise InputError(f"`name` must be a file name of letters, digits and _ . - (it "
                         f"names in.NAME, data.NAME and dump.NAME), got {name!r}")
    writer = _DeckWriter(sim, name)
    script = writer.script(int(steps), int(record_every))
    data = writer.data()
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    files = DeckFiles(out / f"in.{name}", out / f"data.{name}", {"traj": out / f"dump.{name}"},
                      tuple(out / stl for stl in writer.stl))
    for path, text in zip(files.meshes, writer.stl.values(), strict=True):
        path.write_text(text)
    files.data.write_text(data)
    files.script.write_text(script)
    return files


class _DeckWriter:
    """The lines of one deck, checked piece by piece (:func:`write_deck`)."""

    def __init__(self, sim: Simulation, name: str) -> None:
        self.sim, self.name = sim, name
        self.groups: dict[tuple[int, ...], str] = {}
        self.group_lines: list[str] = []
        self.stl: dict[str, str] = {}  # file name -> ASCII STL text
        self.mesh_fix_lines: list[str] = []
        self._refuse_state()
        p = sim.particles
        self.density, self.mass_sets = _densities(p.radius, p.mass, sim.dimension)

    # ------------------------------------------------------------------ refusals
    def _refuse_state(self) -> None:
        sim = self.sim
        if sim.step_count != 0 or sim.pairs.builds:
            raise InputError(f"the simulation was already set up or run (step "
                             f"{sim.step_count}): its contact histories have no place in a "
                             f"data file; build the scene again and write the deck before "
                             f"running it")
        if sim.energy is not None:
            raise InputError("the energy ledger (`energy=True`) is epsd3's, LIGGGHTS has "
                             "none; build the scene without it")
        if sim.tables.dtype != np.float64:
            raise InputError("float32 contact laws (`precision='float32'`) are not "
                             "LIGGGHTS, which computes in double; build the scene in float64")
        if sim.registry is None or sim.type_rows is not None:
            raise InputError("the scene was built from MaterialTables (an ensemble's stacked "
                             "tables), not a PropertyRegistry: a deck needs the "
                             "fix property/global tables; build it from a registry")
        try:
            built = MaterialTables.from_registry(sim.registry, sim.model)
        except PropertyError as exc:
            raise InputError(f"`sim.registry` was changed after the simulation was built and "
                             f"no longer passes LIGGGHTS' checks ({exc}); build the scene "
                             f"again") from None
        if not _same_tables(built, sim.tables):
            raise InputError("`sim.registry` was changed after the simulation was built (its "
                             "tables no longer give the simulation's): the deck would run "
                             "another material; build the scene again")
        self.registry = _deck_registry(sim.registry, sim.model)
        used = sim.particles.type.tolist() + [w.material_type for w in sim.walls]
        used += [t for w in sim.mesh_walls for t in w.material_types]
        if used and min(used) != 1:
            raise InputError(f"the scene's atom types start from {min(used)} (particles and "
                             f"walls): LIGGGHTS refuses a granular run whose types do not "
                             f"start from 1 ('Atom types must start from 1 for granular "
                             f"simulations'); renumber the types")
        dom = sim.domain
        if dom is not None:
            x = sim.particles.x
            out = ~((x >= dom.minimum_lo[:, None]) & (x < dom.minimum_hi[:, None])).all(axis=0)
            if out.any():
                k = int(np.flatnonzero(out)[0])
                raise InputError(f"particle {k} (id {int(sim.particles.id[k])}) at "
                                 f"{x[:, k].tolist()} m lies outside the domain's box "
                                 f"{dom.minimum_lo.tolist()} - {dom.minimum_hi.tolist()} m: "
                                 f"read_data does not take it (LIGGGHTS: 'Did not assign all "
                                 f"atoms correctly'); put it inside the box")
            if sim.dimension == 2 and dom.boundary[4:] != "pp":
                raise InputError(f"a 2D scene whose domain is not periodic in z (boundary "
                                 f"{dom.boundary!r}): LIGGGHTS refuses it ('Cannot run 2d "
                                 f"simulation with nonperiodic Z dimension'); make z periodic")
            if dom.shrink and sim.mesh_walls and not dom.extents:
                raise InputError("a shrink-wrapped domain with mesh walls but no `extents`: "
                                 "LIGGGHTS' shrink-wrapped box also wraps the mesh nodes "
                                 "(FixMesh::box_extent), the Python run's box would not; add "
                                 "the meshes' nodes to `domain.extents`")
        nb = sim.neighbor
        if nb.reset_on_separation:
            raise InputError("`NeighborSettings(reset_on_separation=True)` is an epsd3 "
                             "deviation (histories forgotten at separation) that LIGGGHTS "
                             "does not have")
        if nb.insert_radius:
            raise InputError("`NeighborSettings(insert_radius=...)` stands for an insertion "
                             "fix's particles, which a deck of this scene does not have")

    # ------------------------------------------------------------------ pieces
    def data(self) -> str:
        """The ``read_data`` file: atoms in the local order, densities that give the mass."""
        sim = self.sim
        p = sim.particles
        lo, hi = self.box()
        return format_data(f"LIGGGHTS data file of the epsd3 scene {self.name} "
                           f"(epsd3.liggghts.write_deck)", p, self.density, lo, hi,
                           sim.tables.ntypes, rows=sim.order.index)

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box of the data file (m): the domain's initial box, or around the atoms."""
        sim = self.sim
        dom = sim.domain
        if dom is not None:
            return dom.minimum_lo, dom.minimum_hi
        x, r = sim.particles.x, sim.particles.radius
        nodes = [m.nodes.reshape(-1, 3).T for w in sim.mesh_walls for m in w.meshes]
        x = np.concatenate([x, *nodes], axis=1)  # a mesh lies inside the box, as LIGGGHTS wants
        reach = float(r.max()) if r.size else 1.0
        lo = (x.min(axis=1) if x.size else np.zeros(3)) - reach
        hi = (x.max(axis=1) if x.size else np.zeros(3)) + reach
        if sim.dimension == 2:  # z is periodic in 2D, around the plane z = 0
            lo[2], hi[2] = -reach, reach
        return lo, hi

    def boundary(self) -> str:
        """The ``boundary`` words: the domain's, or shrink-wrapped (z periodic in 2D)."""
        dom = self.sim.domain
        if dom is None:
            return "s s p" if self.sim.dimension == 2 else "s s s"
        b = dom.boundary
        return " ".join(b[2 * d] if b[2 * d] == b[2 * d + 1] else b[2 * d:2 * d + 2]
                        for d in range(3))

    def sort(self) -> str:
        """``atom_modify sort Nfreq binsize`` of the local order (never without a domain)."""
        if self.sim.domain is None:
            return "0 0.0"
        s = self.sim.order.sort
        return f"{s.every} {s.binsize!r}"

    def neighbor_style(self) -> str:
        """``bin`` or ``nsq``: the scene's style, ``nsq`` without a domain (one bin, as the
        Python run lists the pairs), ``bin`` with mesh walls (LIGGGHTS wants it there).

        Raises
        ------
        InputError
            For mesh walls without a domain among more than two particles (LIGGGHTS' bins
            would order a particle's pair forces otherwise than the Python run's one bin),
            or with ``nsq`` (LIGGGHTS refuses it).
        """
        sim = self.sim
        if sim.domain is not None:
            if sim.mesh_walls and sim.neighbor.style == "nsq":
                raise InputError("mesh walls with `NeighborSettings(style='nsq')`: LIGGGHTS "
                                 "refuses them ('Please use style 'bin' in the 'neighbor' "
                                 "command together with triangular walls')")
            return sim.neighbor.style
        if not sim.mesh_walls:
            return "nsq"
        if sim.particles.n > 2:
            raise InputError("mesh walls in a scene without a domain: LIGGGHTS needs "
                             "`neighbor ... bin` with mesh walls, whose bins order the pair "
                             "forces otherwise than the Python run's single bin; give the "
                             "Simulation a Domain (its box and boundary)")
        return "bin"  # at most one pair: its order is the only one

    def group(self, indices: tuple[int, ...] | None) -> str:
        """The group of the particles ``indices`` (None: all), defined once by ids."""
        if indices is None or list(indices) == list(range(self.sim.particles.n)):
            return "all"
        key = tuple(indices)
        if key not in self.groups:
            if len(self.groups) == _MAX_GROUPS - 1:
                raise InputError(f"the fixes act on more than {_MAX_GROUPS - 1} different "
                                 f"groups of particles; LIGGGHTS has at most {_MAX_GROUPS} "
                                 f"groups, all included ('Too many groups')")
            name = f"g{len(self.groups) + 1}"
            self.groups[key] = name
            ids = [str(int(self.sim.particles.id[k])) for k in key]
            if not ids:
                raise InputError("a fix acts on an empty group of particles, which "
                                 "LIGGGHTS' `group ID id` cannot make; leave the fix out")
            for k in range(0, len(ids), _IDS_PER_LINE):
                self.group_lines.append(f"group {name} id {' '.join(ids[k:k + _IDS_PER_LINE])}")
        return self.groups[key]

    def fix_lines(self) -> list[str]:
        """One ``fix`` per fix of the simulation, in its order."""
        model, settings = model_words(self.sim.model)
        lines = []
        for k, fix in enumerate(self.sim.fixes, start=1):
            if isinstance(fix, Gravity):
                mag, direction = _gravity_words(fix.acceleration)
                lines.append(f"fix gravity{k} {self.group(fix.group)} gravity {mag!r} vector "
                             + " ".join(repr(c) for c in direction))
            elif isinstance(fix, PlaneWall | CylinderWall):
                lines.append(f"fix wall{k} {self.group(fix.group)} wall/gran {model} "
                             f"{_primitive_words(fix)}{settings}")
            elif isinstance(fix, AddForce):
                if callable(fix.force):
                    raise InputError(f"fix {k} (AddForce with a callable force) computes its "
                                     f"force in Python; a deck can write only a constant "
                                     f"force (LIGGGHTS' fix addforce with variables is "
                                     f"another language)")
                lines.append(f"fix force{k} {self.group(fix.group)} addforce "
                             + " ".join(repr(float(c)) for c in fix.force))
            elif isinstance(fix, Enforce2D):
                lines.append(f"fix enforce{k} all enforce2d")
            elif isinstance(fix, MeshWall):
                lines += self.mesh_lines(k, fix, model, settings)
            else:
                raise InputError(f"fix {k} ({type(fix).__name__}, hook {fix.hook!r}) has no "
                                 f"LIGGGHTS deck equivalent in write_deck (it writes Gravity, "
                                 f"PlaneWall and CylinderWall primitives, MeshWall, constant "
                                 f"AddForce and Enforce2D)")
        group = tuple(int(k) for k in self.sim.group)
        lines.append(f"fix integrate {self.group(group)} nve/sphere")
        return lines

    def mesh_lines(self, k: int, wall: MeshWall, model: str, settings: str) -> list[str]:
        """``fix mesh/surface`` of each mesh (its STL file next to the script) and the
        ``fix wall/gran ... mesh`` over them."""
        if wall.group is not None:
            raise InputError(f"fix {k} (MeshWall) acts on a group: LIGGGHTS lists a mesh "
                             f"wall's particles by the mesh fix's group OR-ed with the wall's "
                             f"group index, which write_deck does not reproduce; use all")
        lo, hi = self.box()
        ids = []
        for q, mesh in enumerate(wall.meshes, start=1):
            words = _mesh_words(mesh, k, lo, hi)
            fix_id = f"mesh{k}_{q}"
            stl = f"{self.name}.{fix_id}.stl"
            self.stl[stl] = _stl_text(fix_id, mesh.nodes)
            ids.append(fix_id)
            self.mesh_fix_lines.append(f"fix {fix_id} all mesh/surface file {stl} {words}")
        return [f"fix wall{k} all wall/gran {model} mesh n_meshes {len(ids)} meshes "
                f"{' '.join(ids)}{settings}"]

    def script(self, steps: int, every: int) -> str:
        """The input script."""
        sim, name = self.sim, self.name
        nb = sim.neighbor
        reg = self.registry
        model, settings = model_words(sim.model)
        fixes = self.fix_lines()
        modify = f"neigh_modify delay {nb.delay} every {nb.every} check " + (
            "yes" if nb.check else "no")
        if nb.contact_distance_factor != 1.0:
            modify += f" contact_distance_factor {nb.contact_distance_factor!r}"
        head = [f"# LIGGGHTS 3.8.0 deck of the epsd3 scene {name}, written by "
                f"epsd3.liggghts.write_deck", f"# run with: liggghts -in in.{name}  (or: "
                f"epsd3 run in.{name})", "atom_style granular",
                f"atom_modify map array sort {self.sort()}", f"boundary {self.boundary()}",
                "newton off", "communicate single vel yes", f"units {reg.units}"]
        if sim.dimension == 2:
            head.append("dimension 2")
        head += [f"read_data data.{name}",
                 f"neighbor {nb.skin!r} {self.neighbor_style()}", modify]
        lines = head + registry_to_text(reg, liggghts_names=True).splitlines()
        lines += [f"pair_style gran {model}{settings}", "pair_coeff * *",
                  f"timestep {sim.dt!r}"]
        # the masses no density gives, set after read_data
        ids = sim.particles.id
        lines += [f"set atom {int(ids[i])} mass {m!r}" for i, m in self.mass_sets]
        lines += self.group_lines + self.mesh_fix_lines + fixes
        lines += [*_dump_lines(name, steps, every), f"run {steps}"]
        ours = {line.split()[1] for line in self.mesh_fix_lines + fixes}
        taken = sorted(ours & {prop.fix_id for prop in reg if prop.fix_id})
        if taken:
            raise InputError(f"the registry's fix property/global id {taken[0]!r} is also the "
                             f"id of a fix the deck writes; give the table another fix_id")
        return "\n".join(lines) + "\n"


def model_words(model: ContactModel) -> tuple[str, str]:
    """``pair_style gran``'s model keywords and, after them, LIGGGHTS' own options that
    differ from their defaults (a wall writes its primitive between the two).

    Raises
    ------
    InputError
        For an epsd3 option that is on: LIGGGHTS does not know its keyword.
    """
    words = (f"model {model.normal} tangential {model.tangential or 'off'} "
             f"rolling_friction {model.rolling or 'off'}")
    order = [*_LIGGGHTS_OPTION_ORDER, *(n for n, o in OPTIONS.items()
                                        if o.liggghts and n not in _LIGGGHTS_OPTION_ORDER)]
    for opt in OPTIONS.values():
        if not opt.liggghts and getattr(model, opt.name) != opt.default:
            raise InputError(f"the contact model's option `{opt.name}` ({opt.keyword}) is "
                             f"epsd3's own, not LIGGGHTS': {opt.reason}; LIGGGHTS refuses "
                             f"its keyword, so a deck cannot carry it")
    settings = ""
    for name in order:
        opt, value = OPTIONS[name], getattr(model, name)
        if value != opt.default:
            settings += f" {opt.keyword} {'on' if value else 'off'}"
    return words, settings


def _deck_registry(registry: PropertyRegistry, model: ContactModel) -> PropertyRegistry:
    """The registry the deck writes: ``registry``, or in si units a registry in other units
    than si and cgs (``lj``, the default of LIGGGHTS text without ``units``: epsd3's stepper
    has no unit factors, and ``epsd3 run`` runs si and cgs only).

    Raises
    ------
    InputError
        When the si copy fails LIGGGHTS' run checks (its ranges for SI units).
    """
    if registry.units in ("si", "cgs"):
        return registry
    copy = PropertyRegistry(registry.ntypes, "si", registry.soft_particles,
                            registry.hard_particles)
    for prop in registry:
        copy.set(prop.name, prop.style, prop.values, n_cols=prop.n_cols, fix_id=prop.fix_id)
    try:
        copy.require(model.keywords)
    except PropertyError as exc:
        raise InputError(f"the registry is in {registry.units} units, which the deck writes as "
                         f"si (epsd3 runs si and cgs), and LIGGGHTS refuses its tables in si "
                         f"units: {exc}") from None
    return copy


def _same_tables(a: MaterialTables, b: MaterialTables) -> bool:
    """The two hold the same tables, bit for bit."""
    return (a.ntypes == b.ntypes and a.arrays.keys() == b.arrays.keys()
            and all(np.array_equal(a.arrays[k], b.arrays[k]) for k in a.arrays)
            and dict(a.scalars) == dict(b.scalars))


def _densities(radius: np.ndarray, mass: np.ndarray, dimension: int
               ) -> tuple[np.ndarray, list[tuple[int, float]]]:
    """A density per particle whose LIGGGHTS mass (``data_atom``) is ``mass`` to the bit,
    and the (index, mass) of the particles for which none is (their mass is set instead).

    The mass is ``fl(K rho)`` with ``K`` LIGGGHTS' product of the radius powers; ``m / K``
    and its nearest floats are tried.
    """
    k = mass_from_density(radius, np.ones_like(radius), dimension)
    density = mass / k
    found = mass_from_density(radius, density, dimension) == mass
    up, down = density.copy(), density.copy()
    for _ in range(4):  # the floats next to m / K, one to four ulps away on either side
        up, down = np.nextafter(up, np.inf), np.nextafter(down, -np.inf)
        for cand in (up, down):
            hit = ~found & (mass_from_density(radius, cand, dimension) == mass)
            density[hit] = cand[hit]
            found |= hit
    missing = np.flatnonzero(~found)
    return density, [(int(i), float(mass[i])) for i in missing]


def _gravity_words(acceleration: tuple[float, float, float]) -> tuple[float, tuple[float, ...]]:
    """``MAG`` and ``X Y Z`` of ``fix gravity MAG vector X Y Z`` whose acceleration
    (``Gravity.liggghts``, LIGGGHTS' arithmetic) is ``acceleration`` to the bit.

    Raises
    ------
    InputError
        When no such words are found (build the fix with ``Gravity.liggghts``).
    """
    a = np.asarray(acceleration, np.float64)
    mag = float(np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))
    if mag > 0.0:
        for m in (mag, float(np.nextafter(mag, 0.0)), float(np.nextafter(mag, np.inf))):
            for d in (a / m, a):
                direction = tuple(float(c) for c in d)
                if Gravity.liggghts(m, direction).acceleration == tuple(float(c) for c in a):
                    return m, direction
    raise InputError(f"gravity {tuple(acceleration)} m/s^2 is not LIGGGHTS' `fix gravity MAG "
                     f"vector X Y Z` of any magnitude and direction found (LIGGGHTS "
                     f"computes MAG * (X / |X Y Z|)); build it with Gravity.liggghts(MAG, "
                     f"(X, Y, Z))")


def _primitive_words(wall: PlaneWall | CylinderWall) -> str:
    """``primitive type T STYLE ARGS [shear D V]`` of a primitive wall."""
    if isinstance(wall, PlaneWall):
        if wall.plane == "plane":
            raise InputError(f"a general plane wall (PlaneWall.through, normal "
                             f"{wall.normal}) is not a LIGGGHTS primitive (only xplane, "
                             f"yplane, zplane); write it as a mesh or an axis plane")
        words = f"primitive type {wall.material_type} {wall.plane} {wall.offset!r}"
    else:
        words = (f"primitive type {wall.material_type} {wall.cylinder} {wall.radius!r} "
                 f"{wall.c1!r} {wall.c2!r}")
    if wall.shear is not None:
        words += f" shear {'xyz'[wall.shear[0]]} {float(wall.shear[1])!r}"
    return words


def _mesh_words(mesh: TriangleMesh, k: int, lo: np.ndarray, hi: np.ndarray) -> str:
    """``type T [precision P] [curvature DEG] [curvature_tolerant yes]`` of a mesh at rest.

    Raises
    ------
    InputError
        For a moving mesh or one with node velocities, a curvature whose degrees LIGGGHTS
        does not turn into the mesh's cosine, or nodes outside the deck's box (LIGGGHTS
        leaves the corners outside the box active whatever their neighbours).
    """
    what = f"fix {k} (MeshWall), mesh {mesh.name!r}"
    if mesh.moving or mesh.node_v.any():
        raise InputError(f"{what} moves or has node velocities: write_deck writes meshes at "
                         f"rest (no fix move/mesh, surface_vel or surface_ang_vel)")
    nodes = mesh.nodes.reshape(-1, 3)
    boxes = [(lo, hi)] + ([] if mesh.box is None else [mesh.box])
    if not all(((nodes >= a) & (nodes < b)).all() for a, b in boxes):
        raise InputError(f"{what} has nodes outside the box (the simulation's domain or the "
                         f"mesh's own): LIGGGHTS marks corners by the box of the deck; put "
                         f"the mesh inside the box")
    words = f"type {mesh.material_type}"
    if mesh.precision != DEFAULT_PRECISION:
        words += f" precision {mesh.precision!r}"
    if mesh.curvature_cos != DEFAULT_CURVATURE:
        degrees = math.degrees(math.acos(mesh.curvature_cos))
        if math.cos(degrees * math.pi / 180.0) != mesh.curvature_cos:
            raise InputError(f"{what}: no curvature in degrees gives its cosine "
                             f"{mesh.curvature_cos!r} to the bit; build it with curvature=")
        words += f" curvature {degrees!r}"
    if mesh.curvature_tolerant:
        words += " curvature_tolerant yes"
    return words


def _stl_text(name: str, nodes: np.ndarray) -> str:
    """An ASCII STL of the triangles ``nodes`` (k, 3, 3) in m, each coordinate in 17
    digits (LIGGGHTS reads them with ``atof``, exactly); the facet normals are zero
    (LIGGGHTS computes its own)."""
    lines = [f"solid {name}"]
    for tri in nodes:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += [f"      vertex {c[0]!r} {c[1]!r} {c[2]!r}" for c in tri.tolist()]
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def _dump_lines(name: str, steps: int, every: int) -> list[str]:
    """The trajectory dump at the steps ``Simulation.run`` records: step 0 at the setup,
    each multiple of ``every``, and the last step (a ``dump_modify every v_name``
    schedule when ``steps`` is not a multiple)."""
    columns = " ".join(DUMP_COLUMNS)
    fmt = "%d" + " %.17g" * len(DUMP_COLUMNS)
    last = steps - steps % every
    if last == steps:
        return [f"dump traj all custom {every} dump.{name} id {columns}",
                f'dump_modify traj sort id format "{fmt}"']
    # the next dump step after `step`: the next multiple, then the last step, then beyond
    nxt = (f"(step<{last})*(floor(step/{every})*{every}+{every})"
           f"+(step>={last})*(step<{steps})*{steps}+(step>={steps})*(step+{every})")
    return [f'variable traj_next equal "{nxt}"',
            f"dump traj all custom 1 dump.{name} id {columns}",
            f'dump_modify traj every v_traj_next first yes sort id format "{fmt}"']
