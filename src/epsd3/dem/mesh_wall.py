"""``fix wall/gran ... mesh n_meshes N meshes ...``: granular walls made of triangle meshes.

:class:`MeshWall` reproduces LIGGGHTS 3.8.0's ``FixWallGran::post_force_mesh`` with its two
helpers per mesh, ``FixNeighlistMesh`` (which particles each triangle may touch, found at
every neighbor build) and ``FixContactHistoryMesh`` (a history per particle-triangle
contact, in per-particle slots):

* at every neighbor build: the slots are compacted (``sort_contacts``), a moving mesh
  recomputes its surface properties and remembers its nodes, each triangle lists the
  particles near it (``resolveTriSphereNeighbuild`` with a threshold of half the skin, the
  whole skin for a moving mesh; candidates from a k-d tree of the particles, never a loop
  over all triangles), and a contact whose triangle no longer lists the particle is
  dropped (``cleanUpContactJumps``);
* at every force evaluation, mesh after mesh: every contact is marked for deletion; the
  triangles are visited in order and each listed particle's contact resolved
  (:func:`~epsd3.dem.mesh_contact.resolve_tri_sphere`; only the candidates that can have
  come near since the build, by a distance bound taken then, :meth:`MeshWall._slack`, the
  others being apart in LIGGGHTS too); a touching one (or one nearer than
  ``(cdf - 1) R`` with a contact distance factor) is handed to ``handleContact``, which finds
  its slot, or refuses a face contact when a coplanar neighbour triangle already has a
  contact of this particle in this step, or opens a slot (a face contact copying the history
  of a coplanar neighbour's slot); the forces follow with the wall velocity interpolated
  from the node velocities; unmarked contacts are deleted (``cleanUpContacts``).

The decisions of ``handleContact`` depend on the order of the contacts of one particle
(triangle order), so they run as a loop over the rank of a contact within its particle,
vectorised over the particles; the forces are added in LIGGGHTS' loop order (per mesh, per
triangle, per contact).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.contacts import cols, put_cols, wall_contact_geometry
from epsd3.dem.fixes import Hook
from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_contact import FACE, TriContact, resolve_tri_sphere
from epsd3.dem.model import contact_forces
from epsd3.errors import InputError

if TYPE_CHECKING:  # the same layer: the wall reads the simulation it is applied to
    from epsd3.dem.particles import Particles
    from epsd3.dem.simulation import Simulation

__all__ = ["MeshContacts", "MeshWall", "distance_slack", "neighbuild"]

#: The mesh arrays a checkpoint keeps: what a mover changes, and the cached geometry it may
#: rotate between builds.
_MESH_FIELDS = ("nodes", "node_v", "center", "r_bound", "edge_vec", "edge_len",
                "surface_normal", "edge_norm", "area", "obtuse_index")
_I64 = np.dtype(np.int64)
_F64 = np.dtype(np.float64)


def neighbuild(mesh: TriangleMesh, tri: np.ndarray, x: np.ndarray, max_dist: np.ndarray
               ) -> np.ndarray:
    """``TriMesh::resolveTriSphereNeighbuild``: may a sphere near ``tri`` touch it?

    True unless the centre is farther than ``max_dist`` (m; ``cdf R + threshold``) from the
    triangle's plane or from the inside of one of its edge planes. ``x`` is (3, m).
    """
    sn = mesh.surface_normal[tri].T
    d = x - mesh.center[tri].T
    d_norm = np.abs(sn[0] * d[0] + sn[1] * d[1] + sn[2] * d[2])
    ok = ~(d_norm > max_dist)
    d_para_max = max_dist * max_dist
    for k in range(3):
        en = mesh.edge_norm[tri, k].T
        v = x - mesh.nodes[tri, k].T
        dk = en[0] * v[0] + en[1] * v[1] + en[2] * v[2]
        ok &= ~((dk > 0) & (dk * dk > d_para_max))
    return ok


def distance_slack(mesh: TriangleMesh, tri: np.ndarray, x: np.ndarray, reach: np.ndarray
                   ) -> np.ndarray:
    """How far (m) the points ``x`` (3, m) are, from below, from coming within ``reach``
    (m; the contact reach plus the face and edge tolerances) of the triangles ``tri``.

    Two lower bounds, the larger one: the distance to the whole triangle,
    ``sqrt(dn^2 + max(0, d0, d1, d2)^2)`` with ``dn`` the distance to the plane and ``d_i``
    the signed distances outside the edges (the triangle lies inside all three); and the
    distance to what can make a contact: the face, reached only from above it (within
    ``precision`` outside every edge, as ``barysign`` 7 needs) and within ``reach`` of the
    plane, or an active edge (its segment) or corner (its node), an inactive one giving no
    contact. On a smooth mesh, where most edges and corners are inactive, the second keeps
    the neighbours of a touched triangle out of the force evaluation. A moving mesh gets the
    first only: a point of its triangles moves no farther than its nodes, but the region
    above a rotating face can.
    """
    sn = mesh.surface_normal[tri].T
    d = x - mesh.nodes[tri, 0].T
    dn = np.abs(sn[0] * d[0] + sn[1] * d[1] + sn[2] * d[2])
    out = np.full(tri.size, -np.inf)
    feature = np.full(tri.size, np.inf)
    for k in range(3):
        v = x - mesh.nodes[tri, k].T
        en = mesh.edge_norm[tri, k].T
        np.maximum(out, en[0] * v[0] + en[1] * v[1] + en[2] * v[2], out=out)
        corner = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        np.minimum(feature, np.where(mesh.corner_active[tri, k], corner, np.inf), out=feature)
        ev = mesh.edge_vec[tri, k].T  # unit
        t = np.clip(ev[0] * v[0] + ev[1] * v[1] + ev[2] * v[2], 0.0, mesh.edge_len[tri, k])
        w = v - ev * t
        seg = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        np.minimum(feature, np.where(mesh.edge_active[tri, k], seg, np.inf), out=feature)
    whole = np.sqrt(dn * dn + np.square(np.maximum(out, 0.0))) - reach
    if mesh.moving:
        return whole
    face = np.maximum(dn - reach, out - mesh.precision - 1e-9)
    return np.maximum(whole, np.minimum(face, feature - reach))


def _coplanar(mesh: TriangleMesh, u: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``areCoplanarNodeNeighs(u, t)`` element-wise (broadcast), from the sorted pair keys."""
    keys = mesh.coplanar_keys
    key = u * mesh.ntri + t
    if not keys.size:
        return np.zeros(key.shape, bool)
    pos = np.minimum(np.searchsorted(keys, key), keys.size - 1)
    return keys[pos] == key


@dataclass(eq=False)
class MeshContacts:
    """The state of one mesh of a :class:`MeshWall` (``FixContactHistoryMesh`` and lists).

    Attributes
    ----------
    tri, atom : ndarray of int, shape (k,)
        The candidate (triangle, particle) pairs of the last build, by triangle.
    slack : ndarray, shape (k,)
        How far (m) each candidate was from coming near at the last build (a lower bound).
    x_build : ndarray, shape (3, n)
        The particle positions at the last build, m.
    partner : ndarray of int, shape (n, s)
        Per particle, the triangle of each contact slot, -1 for an empty slot.
    history : ndarray, shape (h, n, s)
        The model's history per slot.
    nodes_build : ndarray, shape (ntri, 3, 3)
        The mesh nodes at the last build (LIGGGHTS' ``nodesLastRe``, for a moving mesh).
    """

    tri: NDArray[np.int64]
    atom: NDArray[np.int64]
    partner: NDArray[np.int64]
    history: NDArray[np.float64]
    nodes_build: NDArray[np.float64]
    slack: NDArray[np.float64]
    x_build: NDArray[np.float64]
    keys: NDArray[np.int64] = field(init=False)
    has_v: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        self.keys = self.tri * self.partner.shape[0] + self.atom

    @classmethod
    def empty(cls, mesh: TriangleMesh, n: int, width: int) -> MeshContacts:
        """No candidate, no contact, for ``n`` particles and history ``width``."""
        return cls(np.zeros(0, np.int64), np.zeros(0, np.int64), np.full((n, 1), -1, np.int64),
                   np.zeros((width, n, 1)), mesh.nodes.copy(), np.zeros(0), np.zeros((3, n)))

    def grow(self, k: int) -> None:
        """Room for ``k`` new particles (no contact)."""
        s, h = self.partner.shape[1], self.history.shape[0]
        self.partner = np.concatenate([self.partner, np.full((k, s), -1, np.int64)])
        self.history = np.concatenate([self.history, np.zeros((h, k, s))], axis=1)
        self.x_build = np.concatenate([self.x_build, np.zeros((3, k))], axis=1)
        self.keys = self.tri * self.partner.shape[0] + self.atom

    def widen(self) -> None:
        """One more slot per particle (LIGGGHTS sizes them by the candidates: always room)."""
        h, n, _ = self.history.shape
        self.partner = np.concatenate([self.partner, np.full((n, 1), -1, np.int64)], axis=1)
        self.history = np.concatenate([self.history, np.zeros((h, n, 1))], axis=2)

    def compact(self) -> None:
        """``sort_contacts``: swap the first empty slot with the last filled one, repeatedly."""
        s = self.partner.shape[1]
        while True:
            filled = self.partner >= 0
            first_empty = np.where((~filled).any(axis=1), np.argmax(~filled, axis=1), -1)
            last_filled = np.where(filled.any(axis=1), s - 1 - np.argmax(filled[:, ::-1], axis=1),
                                   -1)
            rows = np.flatnonzero((first_empty > -1) & (last_filled > -1)
                                  & (first_empty < last_filled))
            if not rows.size:
                return
            a, b = first_empty[rows], last_filled[rows]
            self._swap(rows, a, b)

    def _swap(self, rows: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
        pa, pb = self.partner[rows, a], self.partner[rows, b]
        self.partner[rows, a], self.partner[rows, b] = pb, pa
        ha, hb = self.history[:, rows, a], self.history[:, rows, b]
        self.history[:, rows, a], self.history[:, rows, b] = hb, ha

    def drop_unlisted(self) -> None:
        """``cleanUpContactJumps``: drop the contacts whose triangle no longer lists the
        particle, each swapped with the last contact of its particle.

        A contact exists only if it touched at the last step, and a touching particle is
        always listed, so this finds nothing in practice; the loop runs over the particles
        that have such a contact only.
        """
        n = self.partner.shape[0]
        filled = self.partner >= 0
        key = self.partner * n + np.arange(n)[:, None]
        listed = np.isin(key, self.keys)
        for row in np.flatnonzero((filled & ~listed).any(axis=1)):
            count = int(filled[row].sum())
            k = 0
            while k < count:
                if listed[row, k]:
                    k += 1
                    continue
                self.partner[row, k] = -1
                self.history[:, row, k] = 0.0
                last = count - 1
                self.partner[row, [k, last]] = self.partner[row, [last, k]]
                self.history[:, row, [k, last]] = self.history[:, row, [last, k]]
                listed[row, [k, last]] = listed[row, [last, k]]
                count -= 1


@dataclass(eq=False)
class MeshWall:
    """``fix ID group wall/gran <model> ... mesh n_meshes N meshes M1 ... MN``.

    Parameters
    ----------
    meshes : tuple of TriangleMesh
        The meshes in the order of the ``meshes`` list (their forces are added mesh after
        mesh). Each mesh's ``material_type`` picks its material row.
    group : tuple of int, optional
        Indices of the particles the meshes act on (all by default). LIGGGHTS lists the
        particles whose group mask matches the mesh fix's group bitmask OR-ed with the wall
        fix's group *index* (``FixMeshSurface::createWallNeighList``), so with a mesh in
        group ``all`` every particle is listed whatever the wall's group: the deck front end
        passes that set.

    Notes
    -----
    The :class:`~epsd3.dem.simulation.Simulation` calls :meth:`attach` once, :meth:`build`
    at every neighbor build, :meth:`contact_forces` in fix order and :meth:`decide` on the
    other steps; the contact state (:class:`MeshContacts`, one per mesh) lives here.
    """

    hook: ClassVar[Hook] = "mesh_wall"
    meshes: tuple[TriangleMesh, ...]
    group: tuple[int, ...] | None = None
    next_reneighbor: int = field(default=-1, init=False)
    states: list[MeshContacts] = field(default_factory=list, init=False)

    def __post_init__(self) -> None:
        self.meshes = tuple(self.meshes)
        if not self.meshes or not all(isinstance(m, TriangleMesh) for m in self.meshes):
            raise InputError("`meshes` must be a non-empty tuple of TriangleMesh")
        if len({id(m) for m in self.meshes}) != len(self.meshes):
            raise InputError("`meshes` lists one mesh twice")
        if self.group is not None:
            idx = np.asarray(self.group)
            if idx.ndim != 1 or (idx.size and (idx.dtype.kind not in "iu" or idx.min() < 0)):
                raise InputError("`group` must be a tuple of particle indices (integers >= 0)")
            self.group = tuple(int(k) for k in idx)

    @property
    def material_types(self) -> tuple[int, ...]:
        """The meshes' material types."""
        return tuple(m.material_type for m in self.meshes)

    def attach(self, n: int, width: int) -> None:
        """Empty contact state for ``n`` particles and a history of ``width`` doubles."""
        if self.group is not None and self.group and max(self.group) >= n:
            raise InputError(f"the mesh wall's `group` holds particle index {max(self.group)}, "
                             f"but there are {n} particles")
        self.states = [MeshContacts.empty(m, n, width) for m in self.meshes]
        self._members = None
        if self.group is not None:
            self._members = np.zeros(n, bool)
            self._members[list(self.group)] = True

    def adopt(self, old: MeshWall) -> None:
        """Carry over the contact state of ``old`` (a wall of the same meshes, e.g. rebuilt
        from the same script lines between runs)."""
        if old is self:
            return
        if len(old.meshes) != len(self.meshes) or any(
                a.ntri != b.ntri for a, b in zip(old.meshes, self.meshes, strict=True)):
            raise InputError("a mesh wall replacing another must have the same meshes")
        width, n, _ = old.states[0].history.shape
        self.attach(n, width)
        self.states, self.next_reneighbor = old.states, old.next_reneighbor

    def grow(self, k: int) -> None:
        """``k`` particles were appended (they join no group, as in LIGGGHTS' insertion)."""
        for st in self.states:
            st.grow(k)
        if self._members is not None:
            self._members = np.concatenate([self._members, np.zeros(k, bool)])

    # ------------------------------------------------------------------ checkpoints
    def state_arrays(self) -> dict[str, np.ndarray]:
        """Every array the next step reads, by name (for :mod:`epsd3.dem.checkpoint`)."""
        out = {"next": np.array([self.next_reneighbor], np.int64)}
        for q, (mesh, st) in enumerate(zip(self.meshes, self.states, strict=True)):
            out.update({f"{q}.{f}": getattr(mesh, f) for f in _MESH_FIELDS})
            out.update({f"{q}.moving": np.array([mesh.moving]), f"{q}.tri": st.tri,
                        f"{q}.atom": st.atom, f"{q}.partner": st.partner,
                        f"{q}.history": st.history, f"{q}.nodes_build": st.nodes_build,
                        f"{q}.slack": st.slack, f"{q}.x_build": st.x_build})
        return out

    def layout(self, found: dict[str, tuple[tuple[int, ...], np.dtype]], n: int, width: int
               ) -> dict[str, tuple[tuple[tuple[int, ...], ...], np.dtype]]:
        """Allowed shapes and dtype of each array of :meth:`state_arrays`, the candidate and
        slot counts taken from ``found`` (name -> shape, dtype) within their bounds."""
        spec: dict[str, tuple[tuple[tuple[int, ...], ...], np.dtype]] = {
            "next": (((1,),), _I64)}
        for q, mesh in enumerate(self.meshes):
            t = mesh.ntri
            k = found.get(f"{q}.tri", ((0,),))[0]
            k = k[0] if len(k) == 1 and k[0] <= t * n else 0
            shp = found.get(f"{q}.partner", ((n, 1),))[0]
            s = shp[1] if len(shp) == 2 and 1 <= shp[1] <= t + 1 else 1
            for f in ("nodes", "node_v", "edge_vec", "edge_norm", "nodes_build"):
                spec[f"{q}.{f}"] = (((t, 3, 3),), _F64)
            for f in ("center", "surface_normal", "edge_len"):
                spec[f"{q}.{f}"] = (((t, 3),), _F64)
            spec.update({f"{q}.r_bound": (((t,),), _F64), f"{q}.area": (((t,),), _F64),
                         f"{q}.moving": (((1,),), np.dtype(np.bool_)),
                         f"{q}.tri": (((k,),), _I64), f"{q}.atom": (((k,),), _I64),
                         f"{q}.slack": (((k,),), _F64), f"{q}.x_build": (((3, n),), _F64),
                         f"{q}.partner": (((n, s),), _I64),
                         f"{q}.history": (((width, n, s),), _F64)})
            spec[f"{q}.obtuse_index"] = (((t,),), _I64)
        return spec

    def check_state(self, state: dict[str, np.ndarray]) -> str | None:
        """What is wrong with the integer arrays of a state (laid out as :meth:`layout`),
        else None."""
        for q, mesh in enumerate(self.meshes):
            tri, atom, partner = state[f"{q}.tri"], state[f"{q}.atom"], state[f"{q}.partner"]
            n = partner.shape[0]
            if ((tri < 0) | (tri >= mesh.ntri) | (atom < 0) | (atom >= n)).any():
                return f"`{q}.tri`/`{q}.atom` name a triangle or particle that does not exist"
            key = tri * n + atom
            if (np.diff(key) <= 0).any():
                return f"`{q}.tri`/`{q}.atom` are not sorted by triangle and particle"
            if ((partner < -1) | (partner >= mesh.ntri)).any():
                return f"`{q}.partner` names a triangle that does not exist"
        return None

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Put a state of :meth:`state_arrays` (checked) back."""
        self.next_reneighbor = int(state["next"][0])
        for q, (mesh, st) in enumerate(zip(self.meshes, self.states, strict=True)):
            for f in _MESH_FIELDS:
                setattr(mesh, f, state[f"{q}.{f}"].copy())
            mesh.moving = bool(state[f"{q}.moving"][0])
            mesh.touched()
            st.tri, st.atom = state[f"{q}.tri"].copy(), state[f"{q}.atom"].copy()
            st.partner, st.history = state[f"{q}.partner"].copy(), state[f"{q}.history"].copy()
            st.nodes_build = state[f"{q}.nodes_build"].copy()
            st.keys = st.tri * st.partner.shape[0] + st.atom
            st.slack, st.x_build = state[f"{q}.slack"].copy(), state[f"{q}.x_build"].copy()
            st.has_v = bool(mesh.node_v.any())

    # ------------------------------------------------------------------ neighbor build
    def build(self, sim: Simulation, *, setup: bool) -> None:
        """What a neighbor build does to the meshes (module notes), in LIGGGHTS' fix order."""
        p = sim.particles
        skin = sim.neighbor.skin
        cdf = sim.neighbor.contact_distance_factor
        for mesh, st in zip(self.meshes, self.states, strict=True):
            st.compact()  # FixContactHistoryMesh::pre_exchange
            if setup or mesh.moving:  # FixMesh: pbcExchangeBorders -> refreshOwned
                mesh.refresh()
            st.nodes_build = mesh.nodes.copy()
            threshold = skin if mesh.moving else 0.5 * skin
            st.tri, st.atom = self._candidates(mesh, p.x, p.radius, cdf, threshold)
            st.keys = st.tri * p.n + st.atom
            st.slack = self._slack(mesh, st, p, cdf)
            st.has_v = bool(mesh.node_v.any())
            st.x_build = p.x.copy()
            st.drop_unlisted()
        self.next_reneighbor = -1

    def _candidates(self, mesh: TriangleMesh, x: np.ndarray, radius: np.ndarray, cdf: float,
                    threshold: float) -> tuple[np.ndarray, np.ndarray]:
        """``FixNeighlistMesh::handleTriangle`` of every triangle, from a k-d tree."""
        idx = np.arange(x.shape[1]) if self._members is None else np.flatnonzero(self._members)
        if not idx.size:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        reach = float(radius[idx].max()) * cdf + threshold
        from scipy.spatial import cKDTree  # on first use (start-up of decks without meshes)

        atoms = cKDTree(x[:, idx].T)
        tris = cKDTree(mesh.center)
        pairs = tris.sparse_distance_matrix(atoms, float(mesh.r_bound.max()) + reach,
                                            output_type="ndarray")
        tri, atom = pairs["i"].astype(np.int64), idx[pairs["j"]]
        near = pairs["v"] <= mesh.r_bound[tri] + radius[atom] * cdf + threshold
        tri, atom = tri[near], atom[near]
        ok = neighbuild(mesh, tri, cols(x, atom), radius[atom] * cdf + threshold)
        tri, atom = tri[ok], atom[ok]
        order = np.lexsort((atom, tri))
        return tri[order], atom[order]

    @staticmethod
    def _slack(mesh: TriangleMesh, st: MeshContacts, p: Particles, cdf: float) -> np.ndarray:
        """How far each candidate is from coming near, from below (m).

        A candidate comes near when LIGGGHTS' distance drops below ``cdf R``; that distance
        is never below the true distance by more than the face tolerance (``precision``)
        and the edge tolerance (1e-10 m), and it is at least :func:`distance_slack` away.
        Until the next build, it changes by at most the particle's displacement plus the
        triangle's (the largest of its nodes'), so a force evaluation resolves only the
        candidates whose slack is below those: LIGGGHTS resolves the others too and finds
        them apart.
        """
        reach = p.radius.take(st.atom) * (cdf * (1.0 + 1e-6)) + mesh.precision + 1e-9
        return distance_slack(mesh, st.tri, cols(p.x, st.atom), reach)

    def _live(self, mesh: TriangleMesh, st: MeshContacts, x: np.ndarray) -> np.ndarray:
        """The candidates that may be near now (indices into ``st.tri``), see :meth:`_slack`."""
        d = x - st.x_build
        moved = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).take(st.atom)
        if mesh.moving:
            dn = mesh.nodes - st.nodes_build
            node_moved = np.sqrt((dn * dn).sum(axis=2)).max(axis=1)
            moved += node_moved.take(st.tri)
        return np.flatnonzero(st.slack <= moved)

    def decide(self, step: int, skin: float) -> None:
        """``FixMesh::pre_force`` on a step without build: a moving mesh whose nodes moved
        more than half the skin since the last build forces a build at the next step."""
        for mesh, st in zip(self.meshes, self.states, strict=True):
            if not mesh.moving:
                continue
            d = mesh.nodes - st.nodes_build
            dsq = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]
            if np.any(dsq > 0.25 * skin * skin):
                self.next_reneighbor = step + 1

    # ------------------------------------------------------------------ forces
    def contact_forces(self, sim: Simulation, *, update_history: bool) -> int:
        """``post_force_mesh``: every mesh's contacts, forces added in loop order.

        Returns the number of touching contacts.
        """
        total = 0
        for mesh, st in zip(self.meshes, self.states, strict=True):
            total += self._mesh_forces(sim, mesh, st, update_history)
        return total

    def _mesh_forces(self, sim: Simulation, mesh: TriangleMesh, st: MeshContacts,
                     update_history: bool) -> int:
        p = sim.particles
        count = 0
        keep = None
        if st.tri.size:
            cdf = sim.neighbor.contact_distance_factor
            live = self._live(mesh, st, p.x)
            tri, atom = st.tri.take(live), st.atom.take(live)
            rad = p.radius.take(atom)
            res = resolve_tri_sphere(mesh, tri, cols(p.x, atom), rad)
            near = np.flatnonzero((res.gap <= 0.0) | (res.gap < (cdf - 1.0) * rad))
            if near.size:
                # room for every near contact in a new slot (LIGGGHTS sizes the slots by
                # the candidates; new slots go at the first empty one either way)
                sizes = np.bincount(atom.take(near), minlength=p.n)
                busy = np.flatnonzero(sizes)
                need = sizes.take(busy) - (st.partner.take(busy, axis=0) < 0).sum(axis=1)
                for _ in range(int(need.max())):
                    st.widen()
                keep = np.zeros(st.partner.shape, bool)  # markAllContacts
                count = self._handle(sim, mesh, st, keep, res, tri, atom, near, sizes,
                                     update_history)
        if keep is None:
            keep = np.zeros(st.partner.shape, bool)
        gone = ~keep & (st.partner >= 0)  # cleanUpContacts
        if gone.any():  # mostly not, between two steps of resting contacts
            st.partner[gone] = -1
            st.history[:, gone] = 0.0
        return count

    def _handle(self, sim: Simulation, mesh: TriangleMesh, st: MeshContacts,
                keep: np.ndarray, res: TriContact, tri_c: np.ndarray, atom_c: np.ndarray,
                near: np.ndarray, sizes: np.ndarray, update_history: bool) -> int:
        """``handleContact`` of the near contacts (``near`` of the resolved pairs ``tri_c``,
        ``atom_c``; ``sizes`` of them per particle) in loop order, then their forces."""
        p = sim.particles
        atom, tri = atom_c.take(near), tri_c.take(near)
        face = res.barysign.take(near) == FACE
        slot = np.full(near.size, -1, np.int64)
        accepted = np.zeros(near.size, bool)
        if int(sizes.max()) == 1:  # one contact per particle: a single rank
            self._handle_rank(mesh, st, keep, atom, tri, face, np.arange(near.size), slot,
                              accepted)
        else:  # rank of each contact among its particle's, in loop order
            order = np.argsort(atom, kind="stable")
            starts = np.cumsum(sizes) - sizes
            rank = np.empty(near.size, np.int64)
            rank[order] = np.arange(near.size) - starts.take(atom.take(order))
            for r in range(int(rank.max()) + 1):
                c = np.flatnonzero(rank == r)
                self._handle_rank(mesh, st, keep, atom.take(c), tri.take(c), face.take(c), c,
                                  slot, accepted)
        acc = np.flatnonzero(accepted)
        if acc.size == near.size:  # no face contact refused
            a_acc, s_acc, k_acc = atom, slot, near
        else:
            a_acc, s_acc, k_acc = atom.take(acc), slot.take(acc), near.take(acc)
        flat = a_acc * st.partner.shape[1] + s_acc
        h = st.history.shape[0]
        hist_flat = st.history.reshape(h, -1)  # a view: slot s of particle i at i * width + s
        hist = np.take(hist_flat, flat, axis=1)  # the slots after handleContact
        touching = res.gap.take(k_acc) <= 0.0
        m = int(np.count_nonzero(touching))
        if m < touching.size:  # surfacesClose: a near contact forgets its history
            hist[:, ~touching] = 0.0
        if m:
            t_idx = None if m == touching.size else np.flatnonzero(touching)
            k = k_acc if t_idx is None else k_acc.take(t_idx)
            idx = atom_c.take(k)
            v_wall = None
            if mesh.moving or st.has_v:  # LIGGGHTS' "v": barycentric interpolation
                b = res.bary[:, k]
                nv = mesh.node_v[tri_c.take(k)]  # (m, node, xyz)
                v_wall = (b[0][:, None] * nv[:, 0] + b[1][:, None] * nv[:, 1]
                          + b[2][:, None] * nv[:, 2]).T
            geo = wall_contact_geometry(p, idx, res.gap.take(k), -cols(res.delta, k),
                                        np.full(m, mesh.material_type, np.int64), v_wall,
                                        dimension=sim.dimension)
            h_t = hist if t_idx is None else hist[:, t_idx]
            out = contact_forces(sim.model, sim.tables, geo, p.type.take(idx), h_t, dt=sim.dt,
                                 update_history=update_history)
            if t_idx is not None:
                hist[:, t_idx] = h_t
            for d in range(3):  # f[i] += ..., contact after contact (loop order)
                np.add.at(p.force[d], idx, out.force_i[d])
                np.add.at(p.torque[d], idx, out.torque_i[d])
        put_cols(hist_flat, flat, hist)
        return m

    @staticmethod
    def _handle_rank(mesh: TriangleMesh, st: MeshContacts, keep: np.ndarray, a: np.ndarray,
                     t: np.ndarray, face: np.ndarray, c: np.ndarray, slot: np.ndarray,
                     accepted: np.ndarray) -> None:
        """``handleContact`` for one contact of each of the particles ``a`` (distinct)."""
        part = st.partner[a]  # (q, s)
        mine = part == t[:, None]
        first = np.argmax(mine, axis=1)  # the slot of the contact, if it has one
        have = np.take_along_axis(mine, first[:, None], axis=1)[:, 0]
        hv = np.flatnonzero(have)  # haveContact: the slot is kept
        s_have = first.take(hv)
        keep[a[hv], s_have] = True
        slot[c[hv]] = s_have
        accepted[c[hv]] = True
        nw = np.flatnonzero(~have)
        if not nw.size:
            return
        # the coplanar node-neighbour triangles among the other slots of the new ones
        part, an, tn, fn = part[nw], a[nw], t[nw], face[nw]
        others = part >= 0
        cop = others & _coplanar(mesh, np.where(others, part, 0), tn[:, None])
        refuse = fn & (cop & keep[an]).any(axis=1)  # coplanarContactAlready
        go = np.flatnonzero(~refuse)
        if not go.size:
            return
        nw, cop, an, tn, fn = nw[go], cop[go], an[go], tn[go], fn[go]
        empty = st.partner[an] < 0  # room was made before the loop
        s_new = np.argmax(empty, axis=1)
        st.partner[an, s_new] = tn
        keep[an, s_new] = True
        st.history[:, an, s_new] = 0.0
        # a face contact copies the history of the last coplanar slot (checkCoplanarContactHistory)
        fc = np.flatnonzero(fn & cop.any(axis=1))
        if fc.size:
            rows = cop[fc]
            last = rows.shape[1] - 1 - np.argmax(rows[:, ::-1], axis=1)
            st.history[:, an[fc], s_new[fc]] = st.history[:, an[fc], last]
        slot[c[nw]] = s_new
        accepted[c[nw]] = True
