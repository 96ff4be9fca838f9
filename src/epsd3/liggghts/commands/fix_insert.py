"""The insertion fix styles: their rows of ``FIX_STYLES`` and their part of the stepper.

``particletemplate/sphere`` (:func:`~epsd3.liggghts.particle_templates.parse_template`),
``particledistribution/discrete`` with ``/massbased`` and ``/numberbased``
(:func:`~epsd3.liggghts.particle_templates.parse_distribution`), ``insert/pack`` and
``insert/rate/region`` (:mod:`epsd3.liggghts.insert_settings`,
:class:`~epsd3.liggghts.insertion.Insertion`). At a run an insertion fix becomes an
:class:`InsertionHook`, a ``"pre_exchange"`` fix of the stepper: it hands the
:class:`~epsd3.liggghts.insertion.Insertion` the atoms after the drift of its steps and turns
the spheres placed into atoms, as ``ParticleToInsert::insert`` and ``Atom::tag_extend`` do:
at the end of the arrays, with the next free IDs, in group ``all``, the insertion's, the
distribution's and the template's groups (``additional_group`` too), the fixes rebuilt for
the groups that grew.

``insert/stream`` (:class:`~epsd3.liggghts.insert_stream.StreamInsertion`) inserts through
its ``insertion_face``, a ``fix mesh/surface``, whose generator
(:class:`~epsd3.liggghts.insertion_face.InsertionFace`) is kept with the mesh's fix, shared
by every insertion through it; its spheres are held on their way to the face by
:func:`stream_end_of_step` (``FixInsertStream::end_of_step``, done by the first insert/stream
fix for all of them).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from epsd3.dem.fixes import Hook
from epsd3.dem.particles import Particles
from epsd3.liggghts.commands import thermo
from epsd3.liggghts.commands.common import SUBSET, csum
from epsd3.liggghts.commands.run_settings import skin
from epsd3.liggghts.grammar.words import fix_error, refusal
from epsd3.liggghts.insert_settings import parse_insert
from epsd3.liggghts.insert_stream import StreamInsertion
from epsd3.liggghts.insertion import OVERFLOW, Box, Inserted, Insertion
from epsd3.liggghts.insertion_face import InsertionFace
from epsd3.liggghts.particle_templates import SphereTemplate, parse_distribution, parse_template

if TYPE_CHECKING:
    from epsd3.dem.simulation import Simulation
    from epsd3.liggghts.commands.fixes import FixRecord, StepperParts
    from epsd3.liggghts.script import ScriptRunner

__all__ = [
    "InsertionHook",
    "build_insert",
    "build_stream",
    "check_unstepped",
    "define_distribution",
    "define_insert",
    "define_stream",
    "define_template",
    "spheres_to_come",
    "stream_end_of_step",
]


def define_template(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``fix ID group particletemplate/sphere ...``."""
    rec.data["template"] = parse_template(rec.cmd, rec.group, regions=runner.regions,
                                          groups=runner.groups, fixes=runner.fixes)


def define_distribution(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``fix ID group particledistribution/discrete[/massbased|/numberbased] ...``."""
    templates = {fid: other.data.get("template") for fid, other in runner.fixes.items()}
    rec.data["distribution"] = dist = parse_distribution(rec.cmd, rec.group, templates)
    for text in dist.warnings:
        runner.message(f"WARNING: {text}")


def define_insert(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``fix ID group insert/pack|insert/rate/region|insert/stream seed S ...``."""
    distributions = {fid: other.data.get("distribution")
                     for fid, other in runner.fixes.items()}
    settings = parse_insert(rec.cmd, step=runner.step, dt=runner.dt,
                            distributions=distributions, regions=runner.regions,
                            fixes={fid: other.style for fid, other in runner.fixes.items()})
    kind = StreamInsertion if rec.style == "insert/stream" else Insertion
    rec.data["insertion"] = kind(rec.cmd, settings, None, runner.ntypes)


def define_stream(runner: ScriptRunner, rec: FixRecord, words: Sequence[str]) -> None:
    """``fix ID group insert/stream seed S ... insertion_face MESH ...``: its face's
    generator is the mesh's (``useAsInsertionMesh``)."""
    define_insert(runner, rec, words)
    rec.data["every"] = 1  # nevery: end_of_step at every step
    ins: StreamInsertion = rec.data["insertion"]
    mesh_rec = runner.fixes[ins.settings.insertion_face] if ins.settings.insertion_face else None
    if mesh_rec is not None:
        ins.face = _face(mesh_rec)
        ins.planar_style = mesh_rec.style == "mesh/surface/planar"


def build_insert(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    """At a run: ``FixInsert::init``'s checks, and the :class:`InsertionHook`."""
    ins: Insertion = rec.data["insertion"]
    cmd, s = rec.cmd, ins.settings
    if runner.dimension != 3:
        raise fix_error(cmd, "Can use fix insert for 3d simulations only")
    if 0 < ins.next_reneighbor < runner.step:
        raise fix_error(cmd, "'start' step can not be before current step")
    types = [t.atom_type for t in s.distribution.templates]
    if max(types) > runner.ntypes:
        raise refusal(cmd, "Please increase the number of atom types in the 'create_box' "
                           "command to match the number of atom types you use in the "
                           "simulation")
    if s.overlapcheck and "p" in runner.boundary:
        raise cmd.unsupported(f"fix {rec.style} with overlapcheck yes and a periodic boundary "
                              "is not followed by epsd3 (LIGGGHTS checks the overlap with "
                              "periodic images as they were at the step before)")
    if thermo.uses_ledger(runner):
        raise cmd.unsupported(f"fix {rec.style} with the energy ledger (thermo ledger_*): the "
                              "ledger does not follow inserted particles")
    if s.region is not None:
        if s.region not in runner.regions:
            raise fix_error(cmd, "regions used by this command must not be deleted")
        ins.region = runner.regions[s.region]
    parts.fixes.append(InsertionHook(runner, rec))
    parts.types += types


def build_stream(runner: ScriptRunner, rec: FixRecord, parts: StepperParts) -> None:
    """At a run: ``FixInsertStream::init`` (the face must stay and not move), then
    :func:`build_insert`."""
    ins: StreamInsertion = rec.data["insertion"]
    face_id = ins.settings.insertion_face
    if face_id is not None and face_id not in runner.fixes:
        raise rec.cmd.unsupported(f"fix insert/stream after its insertion_face {face_id} was "
                                  f"unfixed is {SUBSET} (LIGGGHTS keeps a dangling pointer)")
    if "p" in runner.boundary:
        raise rec.cmd.unsupported(f"fix insert/stream with a periodic boundary is {SUBSET} "
                                  "(the face's ghost triangles and the ghost atoms of its "
                                  "overlap check are not followed)")
    if ins.face is None:
        raise fix_error(rec.cmd, "must define an insertion face")
    if face_id is not None and any(
            other.style.startswith("move/mesh") and face_id in other.cmd.args[3:5]
            for other in runner.fixes.values()):
        raise fix_error(rec.cmd, "cannot translate, rotate, scale mesh which is used for "
                                 "particle insertion")
    build_insert(runner, rec, parts)


def check_unstepped(hooks: Sequence[InsertionHook], p: Particles, last: int) -> None:
    """``epsd3 check``: what LIGGGHTS may refuse at the insertion steps of a run up to step
    ``last`` that the dry run does not step, for the insertion fixes ``hooks`` (after their
    setup) and the atoms ``p`` at the run's start.

    Each fix's checks of the box (:meth:`InsertionHook.check_unstepped`), then insert/pack's
    "overflow in particle number calculation", which needs more than 200,000 particles' worth
    (of the fix's target: its count, expected volume or mass) already in its region: ruled out
    when all the atoms there can be, those now and the most every insertion of the run can add
    (:meth:`~epsd3.liggghts.insertion.Insertion.most_per_step`, each as large and heavy as the
    largest sphere of its distribution), hold less; else :class:`~epsd3.errors.CannotTell`.
    """
    for hook in hooks:
        hook.check_unstepped(last)
    _check_neighbors(hooks, p, last)
    packs = [h.insertion for h in hooks if h.insertion.pack and h.insertion.steps_until(last)]
    if not packs:
        return
    count, volume, mass = float(p.n), csum(4.0 * np.pi / 3.0 * p.radius ** 3), csum(p.mass)
    for h in hooks:
        ins, templates = h.insertion, h.insertion.settings.distribution.templates
        added = float(ins.steps_until(last) * ins.most_per_step())
        count += added
        volume += added * max(t.volume for t in templates)
        mass += added * max(t.mass for t in templates)
    for ins in packs:
        s, d = ins.settings, ins.settings.distribution
        if s.ntotal_region > 0:  # overflow: more than ntotal + 200,000 spheres in the region
            there, limit, unit = count, s.ntotal_region - OVERFLOW, "spheres"
        elif s.volumefraction > 0.0:  # or 200,000 mean volumes beyond the region's target
            there, limit, unit = volume / d.volume, -OVERFLOW, "mean sphere volumes"
        else:
            there, limit, unit = mass / d.mass, -OVERFLOW, "mean sphere masses"
        if there > limit:
            raise ins.unstepped_unknown(f"the atoms in its region then (up to {there:.6g} "
                                        f"{unit}, and LIGGGHTS stops beyond {limit})")


def _check_neighbors(hooks: Sequence[InsertionHook], p: Particles, last: int) -> None:
    """LIGGGHTS stops with "Neighbor list overflow, boost neigh_modify one" when an atom has
    more than ``one`` (2000) neighbors: ruled out when no more spheres of the smallest
    radius, even overlapping by a tenth of it, fit within the neighbor cutoff
    (``2 r_max cdf + skin``) of a centre; else :class:`~epsd3.errors.CannotTell`."""
    inserting = [h for h in hooks if h.insertion.steps_until(last)]
    if not inserting:
        return
    runner = inserting[0].runner
    radii = [t.radius for h in inserting for t in h.insertion.settings.distribution.templates]
    radii += p.radius.tolist()
    r_min, r_max = min(radii), max(radii)
    cut = 2.0 * r_max * runner.neigh["cdf"] + skin(runner)
    packed = ((cut + 0.9 * r_min) / (0.9 * r_min)) ** 3  # volume of the cut over a sphere's
    one = runner.neigh.get("one", 2000.0)
    if not packed < one:
        raise inserting[0].insertion.unstepped_unknown(
            f"how closely its spheres pack (up to {packed:.3g} neighbors each could fit "
            f"within the cutoff, and LIGGGHTS stops with 'Neighbor list overflow' beyond "
            f"neigh_modify one {one:g})")


def spheres_to_come(sim: Simulation) -> tuple[Particles, np.ndarray, str] | None:
    """Two spheres of every template of the insertion fixes of ``sim``, for time-step advice
    on a scene that its insertions have yet to fill; None without insertion fixes.

    Each sphere has its template's type, radius and mass and its fix's insertion velocity
    (``vel``, the mean of a random one), and sits far from the box and from every other
    sphere (10 m apart around x = 1e6 m), so it touches nothing: the advice evaluates them
    as prospective contacts. Returns the spheres, their densities (kg/m^3) and a sentence
    that says what was added.
    """
    hooks = [f for f in sim.fixes if isinstance(f, InsertionHook)]
    if not hooks:
        return None
    rows: list[tuple[SphereTemplate, tuple[float, float, float]]] = []
    for hook in hooks:
        settings = hook.insertion.settings
        rows += [(t, settings.v_insert) for t in settings.distribution.templates
                 for _ in range(2)]
    k, first_id = len(rows), int(sim.particles.id.max(initial=0)) + 1
    x = np.zeros((3, k))
    x[0] = 1.0e6 + 10.0 * np.arange(k)
    x[1:] = 1.0e6
    spheres = Particles(x=x, v=np.array([v for _, v in rows], np.float64).T,
                        omega=np.zeros((3, k)), radius=np.array([t.radius for t, _ in rows]),
                        mass=np.array([t.mass for t, _ in rows]),
                        type=np.array([t.atom_type for t, _ in rows], np.int64),
                        id=np.arange(first_id, first_id + k, dtype=np.int64))
    named = ", ".join(f"fix {h.rec.cmd.args[0]}" for h in hooks)
    note = (f"the spheres of {named} are inserted during the run: two of each template, "
            "at their insertion velocity, are evaluated with the atoms there now")
    return spheres, np.array([t.density for t, _ in rows]), note


def stream_end_of_step(runner: ScriptRunner, rec: FixRecord, sim: Simulation) -> None:
    """``FixInsertStream::end_of_step``: the first insert/stream fix holds and releases the
    spheres of every insert/stream fix, those of its own group."""
    streams = [other for other in runner.fixes.values() if other.style == "insert/stream"]
    if streams[0] is not rec:
        return
    p = sim.particles
    member = runner.groups[rec.group]
    for other in streams:
        ins: StreamInsertion = other.data["insertion"]
        ins.dt = sim.dt
        ins.hold(sim.step_count, p.id, member, p.x, p.v, p.omega, p.force, p.torque)


def _face(mesh_rec: FixRecord) -> InsertionFace:
    """The insertion face of a mesh fix, made once: the mesh's generator is shared.

    ``useAsInsertionMesh(false)`` turns the mesh's parallelisation off, and with it the
    deletion of the elements outside the box (``deleteUnowned``): the mesh fix's "mesh
    elements have been lost" error of the run's setup no longer applies.
    """
    lost = mesh_rec.data.get("setup_error")
    if lost is not None and "mesh elements have been lost" in lost:
        mesh_rec.data["setup_error"] = None
    face = mesh_rec.data.get("insertion_face")
    if face is None:
        face = mesh_rec.data["insertion_face"] = InsertionFace(mesh_rec.data["mesh"])
    return face


class InsertionHook:
    """An insertion fix in the stepper: ``hook = "pre_exchange"`` (see :mod:`epsd3.dem.fixes`).

    Parameters
    ----------
    runner : ScriptRunner
        Whose atoms, groups and log the insertion changes.
    rec : FixRecord
        The fix (its :class:`~epsd3.liggghts.insertion.Insertion` in ``rec.data``).
    """

    hook: ClassVar[Hook] = "pre_exchange"

    def __init__(self, runner: ScriptRunner, rec: FixRecord) -> None:
        self.runner, self.rec = runner, rec
        self.insertion: Insertion = rec.data["insertion"]

    @property
    def next_reneighbor(self) -> int:
        """The step of the next insertion (``Fix::next_reneighbor``)."""
        return self.insertion.next_reneighbor

    def check_unstepped(self, last: int) -> None:
        """``epsd3 check``: LIGGGHTS' refusals at the insertion steps of a run up to ``last``
        that depend on the box (:meth:`Insertion.check_unstepped
        <epsd3.liggghts.insertion.Insertion.check_unstepped>`)."""
        assert self.runner.domain is not None
        self.insertion.check_unstepped(last, self.runner.domain)

    def pass_unstepped(self, last: int) -> None:
        """A run up to ``last`` that ``epsd3 check`` does not step passed the insertion steps
        (:meth:`Insertion.pass_unstepped <epsd3.liggghts.insertion.Insertion.pass_unstepped>`)."""
        self.insertion.pass_unstepped(last)

    def _box(self) -> Box:
        runner = self.runner
        assert runner.box_lo is not None and runner.box_hi is not None
        return Box(runner.box_lo, runner.box_hi, runner.boundary)

    def _log(self) -> None:
        for text in self.insertion.messages:
            self.runner.message(text)
        self.insertion.messages.clear()

    def setup(self, sim: Simulation) -> None:
        """``FixInsert::setup`` at the run's setup."""
        try:
            self.insertion.setup(sim.dt)
        finally:
            self._log()

    def pre_exchange(self, sim: Simulation) -> None:
        """``FixInsert::pre_exchange``: insert, if this step is an insertion step."""
        p = sim.particles
        self.insertion.dt = sim.dt
        try:
            placed = self.insertion.pre_exchange(sim.step_count + 1, p.x, p.radius, p.mass,
                                                 self._box())
        finally:
            self._log()
        if placed is not None and placed.templates:
            self._create(sim, placed)

    def _create(self, sim: Simulation, placed: Inserted) -> None:
        """The spheres placed become atoms (``ParticleToInsert::insert``, ``tag_extend``)."""
        runner, ins, p = self.runner, self.insertion, sim.particles
        templates = placed.templates
        k = len(templates)
        start = int(p.id.max()) if p.n else 0
        new = Particles.spheres(placed.x, [t.radius for t in templates],
                                mass=[t.mass for t in templates], v=placed.v,
                                omega=placed.omega, type=[t.atom_type for t in templates],
                                id=np.arange(start + 1, start + 1 + k))
        sim.add_particles(new)
        ins.created(new.id)
        runner.density = np.concatenate([runner.density, [t.density for t in templates]])
        joined = {"all", self.rec.group, ins.settings.distribution.group}
        for name, mask in runner.groups.items():
            member = [name in joined or name in t.groups for t in templates]
            runner.groups[name] = np.concatenate([mask, np.array(member, bool)])
        runner.index_of = runner.views = None
        # the fixes again, for the groups that grew (fixes imports this module)
        from epsd3.liggghts.commands.fixes import stepper_parts
        parts = stepper_parts(runner)
        sim.set_fixes(parts.fixes, integrate=parts.integrate)
        runner.walls = parts.walls
