"""A triangle mesh as LIGGGHTS' ``fix mesh/surface`` holds it: geometry and topology.

:class:`TriangleMesh` is a struct of arrays over the triangles of one mesh, in LIGGGHTS'
element order, with the per-triangle values LIGGGHTS caches (``SurfaceMesh``,
``MultiNodeMesh``, ``TriMesh``) computed with its arithmetic, operation for operation, and its
topology (``SurfaceMesh::buildNeighbours``): the neighbours across shared edges, which edges
and corners are active (a contact there counts) and which triangles are coplanar. The
contact with a sphere is :mod:`epsd3.dem.mesh_contact`, the wall fix
:mod:`epsd3.dem.mesh_wall`.

What LIGGGHTS does at setup, in its order (``MultiNodeMeshParallel::initialSetup``): it
reads the elements (skipping the lines of an ``element_exclusion_list`` and every element
with two equal nodes, silently), computes the geometry, builds the topology and checks the
quality (duplicates, angles below ``curvature`` and below the hard limit, more than five
neighbours), failing with its own message naming the element.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epsd3.errors import InputError

__all__ = ["DEFAULT_CURVATURE", "DEFAULT_PRECISION", "NUM_NEIGH_MAX", "Packed", "TriangleMesh"]

#: ``EPSILON_PRECISION`` of ``multi_node_mesh.h``: nodes closer than this per coordinate
#: (m) are the same node.
DEFAULT_PRECISION = 1e-8
#: ``1 - EPSILON_CURVATURE`` of ``surface_mesh.h``: the cosine above which two normals (or
#: edge directions) count as parallel, when no ``curvature`` is given.
DEFAULT_CURVATURE = 1.0 - 0.00001
#: Neighbours a triangle may have (``SurfaceMesh<3,5>`` of ``tri_mesh.h``).
NUM_NEIGH_MAX = 5
_HARD_LIMIT = 0.9999995  # minAngle_hardLimit_: cosine of the smallest angle allowed
_SOFT_LIMIT = math.cos(0.5 * math.pi / 180.0)  # minAngle_softLimit_: a skewed element
_SMALL_CROSS = 1e-15  # calcSurfaceNorm / calcEdgeNormals: a cross product "of length 0"


class Packed(NamedTuple):
    """The per-triangle arrays the contact reads, component-major for fast gathers
    (``np.take(a, tri, axis=-1)``): ``nodes`` and ``edge_vec`` (9, ntri) as [corner * 3 +
    xyz], ``edge_len``, ``surface_normal``, ``edge_active``, ``corner_active`` (3, ntri),
    ``r_bound`` and ``obtuse_index`` (ntri,)."""

    nodes: NDArray[np.float64]
    edge_vec: NDArray[np.float64]
    edge_len: NDArray[np.float64]
    surface_normal: NDArray[np.float64]
    edge_active: NDArray[np.bool_]
    corner_active: NDArray[np.bool_]
    r_bound: NDArray[np.float64]
    obtuse_index: NDArray[np.int64]


def _mag(v: np.ndarray) -> np.ndarray:
    """``vectorMag3D`` over the last axis: ``sqrt(v0*v0 + v1*v1 + v2*v2)``."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1] + v[..., 2] * v[..., 2])


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``vectorDot3D`` over the last axis, LIGGGHTS' order of the sum."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``vectorCross3D`` over the last axis."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _scale_inv(v: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``vectorScalarDiv3D``: ``(1/s) * v`` (LIGGGHTS multiplies by the reciprocal)."""
    return (1.0 / s)[..., None] * v


def _comp_equal(a: np.ndarray, b: np.ndarray, prec: float) -> np.ndarray:
    """``MathExtraLiggghts::compDouble`` element-wise: equal, or ``|a - b| < prec``."""
    x = a - b
    return (a == b) | ((x < prec) & (x > -prec))


def _nodes_equal(a: np.ndarray, b: np.ndarray, prec: float) -> np.ndarray:
    """``nodesAreEqual`` over the last axis (3 coordinates)."""
    return _comp_equal(a, b, prec).all(axis=-1)


class TriangleMesh:
    """The triangles of one ``fix mesh/surface``, with LIGGGHTS' cached geometry and topology.

    Parameters
    ----------
    nodes : array_like, shape (k, 3, 3)
        The nodes in m, ``[element, corner, xyz]``, in file order, after the mesh
        transforms (``scale``, ``move``, ``rotate``) are applied.
    material_type : int, default 1
        The mesh's atom type (``type``), from 1; it picks its row of the material tables.
    curvature : float, optional
        The ``curvature`` keyword in degrees, 0 < curvature <= 60: two triangles whose normals
        differ by less are coplanar, two edges closer to parallel are colinear. By default
        LIGGGHTS' cosine ``1 - 1e-5`` (about 0.26 degrees).
    curvature_tolerant : bool, default False
        ``curvature_tolerant yes``: an element with an angle below ``curvature`` is kept
        (LIGGGHTS prints a warning) instead of refused.
    precision : float, default 1e-8
        The ``precision`` keyword in m: nodes closer than this in every coordinate are the
        same node (for the topology and for dropping elements with two equal nodes); it
        also widens the face region of the contact (``resolveTriSphereContactBary``).
    line_numbers : array_like of int, optional
        LIGGGHTS' line number of each element (the line of its ``facet`` in an ASCII STL,
        its index from 1 in a binary one), shape (k,); by default 1 to k. The messages name
        them and ``exclusions`` refers to them.
    exclusions : sequence of int, default ()
        The line numbers of an ``element_exclusion_list read`` file, sorted as LIGGGHTS
        sorts them; the elements at those lines are skipped as LIGGGHTS' reader skips them
        (it walks the sorted list along the elements: a number matching no element stops
        the list there).
    name : str, default "mesh"
        The mesh's fix ID, for the messages.
    box : tuple of two array_like, optional
        ``(lo, hi)`` of the simulation box in m. LIGGGHTS leaves a corner outside the box
        (``Domain::is_in_subdomain``) active whatever its neighbours; without a box every
        corner is inside.

    Attributes
    ----------
    nodes : ndarray, shape (ntri, 3, 3)
        The nodes of the kept elements in m. A mover changes them in place and then calls
        :meth:`moved`.
    ids : ndarray of int, shape (ntri,)
        LIGGGHTS' element ids: 0 to ntri - 1 in the order kept.
    line_numbers : ndarray of int, shape (ntri,)
    node_v : ndarray, shape (ntri, 3, 3)
        Node velocities in m/s (zeros until a mover sets them). A mesh that is
        :attr:`moving` reads them at every contact; a mesh at rest with velocities
        (``surface_vel``) reads those it had at the last neighbor build.
    center : ndarray, shape (ntri, 3)
        ``(n0 + n1 + n2) / 3`` summed from 0 and multiplied by ``1/3.``, as LIGGGHTS does.
    r_bound : ndarray, shape (ntri,)
        Largest distance from the centre to a node in m (the bounding sphere).
    edge_vec : ndarray, shape (ntri, 3, 3)
        Unit edge vectors, edge i from node i to node (i + 1) % 3.
    edge_len : ndarray, shape (ntri, 3)
        Edge lengths in m.
    surface_normal : ndarray, shape (ntri, 3)
        Unit normal ``edge_vec[0] x edge_vec[1]``, normalised.
    edge_norm : ndarray, shape (ntri, 3, 3)
        Unit in-plane edge normals ``edge_vec[i] x surface_normal``, pointing out of the
        triangle.
    area : ndarray, shape (ntri,)
        ``0.5 |edge_vec[0] x edge_vec[1]| edge_len[0] edge_len[1]`` in m^2.
    obtuse_index : ndarray of int, shape (ntri,)
        LIGGGHTS' ``obtuseAngleIndex``: 2 when the angle at node 2 is obtuse, else -1 (its
        loop over the three nodes keeps only the last node's verdict, so an obtuse angle at
        node 0 or 1 is not marked; the corner contact reads it as LIGGGHTS does).
    n_neighs : ndarray of int, shape (ntri,)
        Neighbours across shared edges.
    neigh_faces : ndarray of int, shape (ntri, 5)
        Their ids, -1 padded.
    edge_active, corner_active : ndarray of bool, shape (ntri, 3)
        Whether a contact on edge i (from node i) or at node i of the element counts.
    coplanar_pairs : ndarray of int, shape (q, 2)
        Every ordered pair ``(a, b)`` of distinct elements that share a node and whose
        normals are parallel within ``curvature`` (``areCoplanarNodeNeighs``), sorted:
        the contact history is handed over between them.
    curvature_cos : float
        The cosine LIGGGHTS compares with.
    n_skewed : int
        Elements with an angle below 0.5 degrees (LIGGGHTS' soft limit: it warns "Mesh
        contains highly skewed element").
    n_overlapping : int
        Coplanar element pairs that share an edge and overlap (LIGGGHTS warns of them).
    moving : bool
        Whether the mesh moves (LIGGGHTS' ``isMoving``): its nodes are watched by the
        neighbor rule, its candidates found with the whole skin, its surface properties
        recomputed at every build, its node velocities read at every contact. A mover sets
        it when it is created, before the run's setup (LIGGGHTS' ``registerMove``), so that
        the setup's lists are a moving mesh's; :meth:`moved` sets it too.

    Raises
    ------
    InputError
        A node that is NaN or inf, an element that is duplicate, has an angle below the
        curvature (unless tolerated) or below LIGGGHTS' hard limit (a degenerate element),
        more than five neighbours, a mesh of no element or one smaller than 1e-4 m: each
        with LIGGGHTS' message, naming the element and its line.
    """

    def __init__(
        self,
        nodes: ArrayLike,
        *,
        material_type: int = 1,
        curvature: float | None = None,
        curvature_tolerant: bool = False,
        precision: float = DEFAULT_PRECISION,
        line_numbers: ArrayLike | None = None,
        exclusions: Sequence[int] = (),
        name: str = "mesh",
        box: tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None:
        self.name = str(name)
        raw = np.array(nodes, dtype=np.float64)
        if raw.ndim != 3 or raw.shape[1:] != (3, 3):
            raise InputError(f"mesh {self.name}: `nodes` must have shape (k, 3, 3) "
                             f"[element, corner, xyz], got {raw.shape}")
        lines = (np.arange(1, raw.shape[0] + 1) if line_numbers is None
                 else np.array(line_numbers, dtype=np.int64).reshape(-1))
        if lines.shape != (raw.shape[0],):
            raise InputError(f"mesh {self.name}: `line_numbers` must hold one number per "
                             f"element ({raw.shape[0]}), got {lines.size}")
        bad = np.flatnonzero(~np.isfinite(raw).all(axis=(1, 2)))
        if bad.size:
            k = int(bad[0])
            raise InputError(f"mesh {self.name}: element {k} (line {int(lines[k])}) has a node "
                             f"that is NaN or inf: {raw[k].tolist()}; every node must be finite")
        if not (0.0 <= precision <= 0.001) or not np.isfinite(precision):
            raise InputError(f"mesh {self.name}: 0 < precision < 0.001 required, got "
                             f"{precision!r}")
        if curvature is not None and not 0.0 < curvature <= 60.0:
            raise InputError(f"mesh {self.name}: 0° < curvature < 60° required, got "
                             f"{curvature!r}")
        if int(material_type) < 1:
            raise InputError(f"mesh {self.name}: 'type' > 0 required, got {material_type!r}")
        self.material_type = int(material_type)
        self.precision = float(precision) if precision > 0.0 else DEFAULT_PRECISION
        self.curvature_cos = (DEFAULT_CURVATURE if curvature is None
                              else math.cos(curvature * math.pi / 180.0))
        self.curvature_tolerant = bool(curvature_tolerant)
        keep = _not_excluded(lines, np.asarray(exclusions, dtype=np.int64))
        p = self.precision
        keep &= ~(_nodes_equal(raw[:, 0], raw[:, 1], p) | _nodes_equal(raw[:, 1], raw[:, 2], p)
                  | _nodes_equal(raw[:, 0], raw[:, 2], p))  # MultiNodeMesh::addElement
        self.nodes = raw[keep]
        self.line_numbers = lines[keep]
        ntri = self.nodes.shape[0]
        if ntri == 0 or float(self.nodes.max() - self.nodes.min()) < 1e-4:
            raise InputError(f"mesh {self.name}: Mesh error - root causes: (a) mesh empty or "
                             f"(b) dimensions too small - use different unit system")
        self.ids = np.arange(ntri, dtype=np.int64)
        self.node_v = np.zeros_like(self.nodes)
        self.moving = False
        self._packed: Packed | None = None
        self._box = None if box is None else (np.asarray(box[0], float),
                                              np.asarray(box[1], float))
        self.center = self._centre()
        vec = self.center[:, None, :] - self.nodes
        self.r_bound = np.maximum(np.maximum(np.maximum(0.0, _mag(vec[:, 0])), _mag(vec[:, 1])),
                                  _mag(vec[:, 2]))
        self.refresh()
        self._build_topology()
        self._quality_check()

    @property
    def ntri(self) -> int:
        """Number of triangles."""
        return int(self.nodes.shape[0])

    def packed(self) -> Packed:
        """The contact's arrays (:class:`Packed`), copied again after :meth:`refresh` and
        :meth:`moved`."""
        if self._packed is None:
            k = self.ntri
            self._packed = Packed(
                np.ascontiguousarray(self.nodes.reshape(k, 9).T),
                np.ascontiguousarray(self.edge_vec.reshape(k, 9).T),
                np.ascontiguousarray(self.edge_len.T), np.ascontiguousarray(self.surface_normal.T),
                np.ascontiguousarray(self.edge_active.T),
                np.ascontiguousarray(self.corner_active.T), self.r_bound.copy(),
                self.obtuse_index.copy())
        return self._packed

    # ------------------------------------------------------------------ geometry
    @property
    def box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """``(lo, hi)`` of the simulation box the mesh was built with (m), None without."""
        return self._box

    def _centre(self) -> np.ndarray:
        """``center_``: zero, plus each node in turn, times ``1/3.`` (``vectorScalarDiv3D``)."""
        n = self.nodes
        c = n[:, 0] + 0.0
        c = n[:, 1] + c
        c = n[:, 2] + c
        return (1.0 / 3.0) * c

    def refresh(self) -> None:
        """Recompute the surface properties from :attr:`nodes` (``recalcLocalSurfProperties``).

        Edge vectors and lengths, surface and edge normals, the obtuse-angle index and the
        area, each with LIGGGHTS' arithmetic. LIGGGHTS does this at the setup and, for a
        moving mesh, at every neighbor build; between builds it keeps them (a translation)
        or rotates them with the mesh (a rotation).
        """
        n = self.nodes
        with np.errstate(invalid="ignore", divide="ignore"):
            vec = n[:, [1, 2, 0]] - n  # node (i + 1) % 3 minus node i
            length = _mag(vec)
            vec = _scale_inv(vec, length)
            normal = _cross(vec[:, 0], vec[:, 1])
            normal = _scale_inv(normal, _mag(normal))
            enorm = _cross(vec, normal[:, None, :])
            emag = _mag(enorm)
            enorm = np.where((emag < _SMALL_CROSS)[..., None], vec[:, [1, 2, 0]],
                             _scale_inv(enorm, emag))
            self.edge_vec, self.edge_len = vec, length
            self.surface_normal, self.edge_norm = normal, enorm
            self.obtuse_index = np.where(_dot(vec[:, 2], vec[:, 1]) > 0.0, 2, -1)
            self.area = 0.5 * _mag(_cross(vec[:, 0], vec[:, 1])) * length[:, 0] * length[:, 1]
        self._angle_dots = _dot(vec, vec[:, [2, 0, 1]])  # calcObtuseAngleIndex's dot per node
        self._packed = None

    def moved(self) -> None:
        """Take note that a mover changed :attr:`nodes` in place (a rigid motion).

        Recomputes the centres as LIGGGHTS' ``MultiNodeMesh::move``/``rotate`` do (the
        bounding radii stay: LIGGGHTS recomputes them only for a deforming mesh) and marks
        the mesh moving, so that the neighbor rule watches its nodes and every neighbor
        build calls :meth:`refresh`, as LIGGGHTS' ``refreshOwned`` does. The topology stays.
        The cached vectors (:attr:`edge_vec`, :attr:`edge_norm`, :attr:`surface_normal`)
        follow a translation unchanged; a rotating mover rotates them itself between
        builds, as LIGGGHTS rotates its element properties.
        """
        self.center = self._centre()
        self.moving = True
        self.touched()

    def touched(self) -> None:
        """Take note that arrays of the mesh were changed in place (the contact reads copies
        of them, :meth:`packed`, made again at its next call)."""
        self._packed = None

    # ------------------------------------------------------------------ topology
    def _candidate_pairs(self) -> np.ndarray:
        """Pairs ``(i, j)``, ``j < i``, whose bounding spheres overlap, sorted by (i, j)."""
        from scipy.spatial import cKDTree  # on first use (start-up of decks without meshes)

        rmax = float(self.r_bound.max())
        tree = cKDTree(self.center)
        pairs = tree.query_pairs(2.0 * rmax * (1.0 + 1e-9), output_type="ndarray")
        pairs = np.sort(pairs, axis=1)[:, ::-1]  # (i, j) with j < i
        c = self.center
        d = c[pairs[:, 0]] - c[pairs[:, 1]]
        radsum = self.r_bound[pairs[:, 0]] + self.r_bound[pairs[:, 1]]
        pairs = pairs[~(_dot(d, d) > radsum * radsum)]  # share2Nodes' bounding test
        order = np.lexsort((pairs[:, 1], pairs[:, 0]))
        return pairs[order]

    def _build_topology(self) -> None:
        """``SurfaceMesh::buildNeighbours``: neighbours, edge and corner activity.

        The elements are visited in order and each is paired with the earlier ones whose
        bounding sphere overlaps (LIGGGHTS' region neighbor list); every pair sharing two
        nodes is a shared edge, handled in that order (``handleSharedEdge``). Only an edge
        shared by three or more elements depends on the order (the last pair decides), and
        then the earlier elements of one element are taken by id, where LIGGGHTS takes them
        in the order of its bins.
        """
        ntri, p = self.ntri, self.precision
        pairs = self._candidate_pairs()
        i, j = pairs[:, 0], pairs[:, 1]
        eq = _nodes_equal(self.nodes[i][:, :, None, :], self.nodes[j][:, None, :, :], p)
        flat = eq.reshape(-1, 9)  # node a of i (outer loop), node b of j (inner loop)
        nshared = flat.sum(axis=1)
        dup = np.flatnonzero(nshared == 3)
        self._duplicates = (i[dup], j[dup])
        share = nshared >= 2
        self._sharing = (i[nshared >= 1], j[nshared >= 1])
        i, j, flat = i[share], j[share], flat[share]
        # share2Nodes: the first two matches in (a, b) order
        first = np.argmax(flat, axis=1)
        rest = flat.copy()
        rest[np.arange(rest.shape[0]), first] = False
        second = np.argmax(rest, axis=1)
        ia, ja, ib, jb = first // 3, first % 3, second // 3, second % 3
        i_edge = np.where(ia + ib == 2, 2, np.minimum(ia, ib))
        j_edge = np.where(ja + jb == 2, 2, np.minimum(ja, jb))
        sn = self.surface_normal
        coplanar = np.abs(_dot(sn[i], sn[j])) >= self.curvature_cos  # areCoplanar
        # coplanarNeighsOverlap: the third nodes on the same side of the shared edge
        p_ref = self.nodes[i, i_edge]
        e_n = self.edge_norm[i, i_edge]
        dot1 = _dot(self.nodes[i, (i_edge + 2) % 3] - p_ref, e_n)
        dot2 = _dot(self.nodes[j, (j_edge + 2) % 3] - p_ref, e_n)
        overlap = dot1 * dot2 > 0.0
        self.n_overlapping = int((coplanar & overlap).sum())
        flip = ~coplanar | overlap  # else both edges inactive
        # ids equal indices: i > j, so j's edge is the inactive one of a non-coplanar pair
        edge_active = np.ones((ntri, 3), bool)
        keys = np.stack([i * 3 + i_edge, j * 3 + j_edge], axis=1).ravel()
        vals = np.stack([flip, np.zeros(i.size, bool)], axis=1).ravel()
        # the last assignment of each (element, edge) in call order wins
        last = keys.size - 1 - np.unique(keys[::-1], return_index=True)[1]
        edge_active.reshape(-1)[keys[last]] = vals[last]
        self.edge_active = edge_active
        # neighbour lists in call order: every pair appends j to i and i to j
        who = np.stack([i, j], axis=1).ravel()
        other = np.stack([j, i], axis=1).ravel()
        order = np.argsort(who, kind="stable")
        who, other = who[order], other[order]
        self.n_neighs = np.bincount(who, minlength=ntri).astype(np.int64)
        rank = np.arange(who.size) - np.repeat(np.cumsum(self.n_neighs) - self.n_neighs,
                                               self.n_neighs)
        self.neigh_faces = np.full((ntri, NUM_NEIGH_MAX), -1, np.int64)
        fits = rank < NUM_NEIGH_MAX
        self.neigh_faces[who[fits], rank[fits]] = other[fits]
        self._corner_activity(i, ia, ja, ib, jb, j)
        self._coplanar_node_neighbours()

    def _corner_activity(self, i: np.ndarray, ia: np.ndarray, ja: np.ndarray,
                         ib: np.ndarray, jb: np.ndarray, j: np.ndarray) -> None:
        """``handleCorner`` of every node of every element.

        LIGGGHTS walks from the element across shared edges to every element holding the
        node (``checkNodeRecursive``): the set is the connected fan of the node, whatever
        the walk's order. The corner is inactive when two of the fan's edges at the node are
        colinear (with distinct far ends) or none of them is active; else it is active in
        the fan's element of the largest id only.
        """
        from scipy.sparse import coo_matrix  # on first use (start-up of decks without meshes)
        from scipy.sparse.csgraph import connected_components

        ntri, p = self.ntri, self.precision
        a = np.concatenate([i * 3 + ia, i * 3 + ib])  # (more than five neighbours is
        b = np.concatenate([j * 3 + ja, j * 3 + jb])  # refused, so every pair is listed)
        graph = coo_matrix((np.ones(a.size), (a, b)), shape=(3 * ntri, 3 * ntri))
        ncomp, label = connected_components(graph, directed=False)
        corner = np.arange(3 * ntri)
        tri, node = corner // 3, corner % 3
        prev = (node + 2) % 3
        ea = self.edge_active
        any_active = np.zeros(ncomp, bool)
        np.logical_or.at(any_active, label, ea[tri, node] | ea[tri, prev])
        max_id = np.full(ncomp, -1, np.int64)
        np.maximum.at(max_id, label, self.ids[tri])
        colinear = np.zeros(ncomp, bool)
        # each corner contributes its two edges at the node and their far ends
        order = np.argsort(label, kind="stable")
        lab = label[order]
        size = np.bincount(lab, minlength=ncomp)
        start = np.cumsum(size) - size
        for s in np.unique(size):
            comps = np.flatnonzero(size == s)
            members = order[start[comps][:, None] + np.arange(s)]  # (c, s) corners
            t, m = members // 3, members % 3
            edges = np.concatenate([self.edge_vec[t, m], self.edge_vec[t, (m + 2) % 3]], axis=1)
            ends = np.concatenate([self.nodes[t, (m + 1) % 3], self.nodes[t, (m + 2) % 3]],
                                  axis=1)
            # edgeList is filled per element: edge at the node, then the one into it
            edges = edges.reshape(len(comps), 2, s, 3).transpose(0, 2, 1, 3).reshape(
                len(comps), 2 * s, 3)
            ends = ends.reshape(len(comps), 2, s, 3).transpose(0, 2, 1, 3).reshape(
                len(comps), 2 * s, 3)
            dots = np.abs(_dot(edges[:, :, None, :], edges[:, None, :, :]))
            same = _nodes_equal(ends[:, :, None, :], ends[:, None, :, :], p)
            upper = np.triu(np.ones((2 * s, 2 * s), bool), 1)
            colinear[comps] = ((dots > self.curvature_cos) & ~same & upper).any(axis=(1, 2))
        active = ~colinear[label] & any_active[label] & (self.ids[tri] == max_id[label])
        if self._box is not None:  # is_in_subdomain: lo <= x < hi; outside, it stays active
            lo, hi = self._box
            x = self.nodes[tri, node]
            inside = ((x >= lo) & (x < hi)).all(axis=1)
            active |= ~inside
        self.corner_active = active.reshape(ntri, 3)

    def _coplanar_node_neighbours(self) -> None:
        """The ordered pairs of :attr:`coplanar_pairs` (``areCoplanarNodeNeighs``, strict)."""
        a, b = self._sharing
        sn = self.surface_normal
        cop = np.abs(_dot(sn[a], sn[b])) > self.curvature_cos
        a, b = a[cop], b[cop]
        both = np.concatenate([np.stack([a, b], axis=1), np.stack([b, a], axis=1)])
        self.coplanar_pairs = both[np.lexsort((both[:, 1], both[:, 0]))]
        self.coplanar_keys = self.coplanar_pairs[:, 0] * self.ntri + self.coplanar_pairs[:, 1]

    # ------------------------------------------------------------------ checks
    def _where(self, k: int) -> str:
        return f"element {int(self.ids[k])} (line {int(self.line_numbers[k])})"

    def _quality_check(self) -> None:
        """``SurfaceMesh::qualityCheck`` (and the neighbour count of ``buildNeighbours``)."""
        di, dj = self._duplicates
        if di.size:
            k = np.lexsort((dj, di))[0]
            a, b = int(di[k]), int(dj[k])
            raise InputError(
                f"Mesh {self.name}: elements {a} and {b} (lines {int(self.line_numbers[a])} and "
                f"{int(self.line_numbers[b])}) are duplicate. Fix mesh: Bad mesh, cannot "
                f"continue. You can try re-running with 'heal auto_remove_duplicates'")
        neg = -self._angle_dots
        self.n_skewed = int((neg > _SOFT_LIMIT).any(axis=1).sum())
        low = np.flatnonzero((neg > self.curvature_cos).any(axis=1))
        if low.size and not self.curvature_tolerant:
            deg = math.degrees(math.acos(self.curvature_cos))
            raise InputError(
                f"Mesh {self.name}: The minumum angle of mesh {self._where(int(low[0]))} is "
                f"lower than the specified curvature. Increase mesh quality or decrease "
                f"curvature (currently {deg:f}°). Fix mesh: Bad mesh, cannot continue. You can "
                f"try setting 'curvature' to 1e-5 or lower or use 'curvature_tolerant yes'")
        hard = np.flatnonzero((neg > _HARD_LIMIT).any(axis=1))
        if hard.size:
            raise InputError(
                f"Mesh {self.name}: {hard.size} mesh elements have a really unreasonably high "
                f"aspect ratio (hard limit: smallest angle must be > "
                f"{math.degrees(math.acos(_HARD_LIMIT)):f} °), the first "
                f"{self._where(int(hard[0]))}: a degenerate triangle. Fix mesh: Bad mesh, "
                f"cannot continue. You will need to fix or remove these element (the "
                f"'element_exclusion_list' feature removes them)")
        many = np.flatnonzero(self.n_neighs > NUM_NEIGH_MAX)
        if many.size:
            raise InputError(
                f"Mesh {self.name}: {many.size} mesh elements have more than {NUM_NEIGH_MAX} "
                f"neighbors, the first {self._where(int(many[0]))} with "
                f"{int(self.n_neighs[many[0]])}. Fix mesh: Bad mesh, cannot continue. Possibly "
                f"corrupt elements with too many neighbors (the 'element_exclusion_list' "
                f"feature removes them)")


def _not_excluded(lines: NDArray[np.int64], exclusions: NDArray[np.int64]) -> np.ndarray:
    """Which elements LIGGGHTS' STL reader keeps, given the sorted exclusion list.

    The reader compares each element's line with the list entry at its pointer only; on a
    match it skips the element and moves the pointer past that entry and its repeats (never
    past the last entry).
    """
    keep = np.ones(lines.size, bool)
    if not exclusions.size:
        return keep
    excl = np.sort(exclusions)
    k, pos = 0, 0
    while True:
        hit = np.flatnonzero(lines[pos:] == excl[k])
        if not hit.size:
            return keep
        at = pos + int(hit[0])
        keep[at] = False
        pos = at + 1
        if k >= excl.size - 1:
            continue  # the pointer stays on the last entry
        k += 1
        while excl[k - 1] == excl[k] and k < excl.size - 1:
            k += 1
