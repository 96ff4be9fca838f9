"""The contact of spheres with mesh triangles: ``TriMesh::resolveTriSphereContactBary``.

For a batch of (sphere, triangle) candidate pairs this computes what LIGGGHTS 3.8.0's
``tri_mesh_I.h`` computes for each, in its order of operations (so the float64 results are
its bits): the barycentric coordinates of the centre, their sign pattern ``barysign`` (which
region of the triangle's plane the centre projects into: the face, beside an edge, beyond a
corner), the closest point of the face, edge or corner, the vector ``delta`` from the centre
to it, the distance and the gap ``distance - R``.

An edge or corner that is inactive (:attr:`TriangleMesh.edge_active
<epsd3.dem.mesh.TriangleMesh.edge_active>`, ``corner_active``) gives no contact: its gap is
``1e6 - R`` (``LARGE_TRIMESH``), as for LIGGGHTS' spheres (``skip_inactive``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.mesh import TriangleMesh

__all__ = ["FACE", "LARGE_TRIMESH", "SMALL_TRIMESH", "TriContact", "resolve_tri_sphere"]

#: ``SMALL_TRIMESH`` of ``tri_mesh_I.h``: the tolerance (m) along an edge.
SMALL_TRIMESH = 1.0e-10
#: ``LARGE_TRIMESH``: the distance (m) of an inactive edge or corner.
LARGE_TRIMESH = 1000000.0
#: ``barysign`` of a face contact (all three barycentric coordinates above the tolerance).
FACE = 7

# by barysign: an edge region (3, 5, 6: edges 0, 2, 1) or a corner region (1, 2, 4: nodes
# 0, 1, 2), and that edge's or node's index
_IS_EDGE = np.array([False, False, False, True, False, True, True, False])
_IS_CORNER = np.array([False, True, True, False, True, False, False, False])
_INDEX = np.array([-1, 0, 1, 0, 2, 2, 1, -1])


class TriContact(NamedTuple):
    """The contact of each (sphere, triangle) pair (m pairs).

    Attributes
    ----------
    gap : ndarray, shape (m,)
        ``distance - R`` in m (LIGGGHTS' ``deltan``); a contact where it is ``<= 0``.
        ``1e6 - R`` for an inactive edge or corner.
    delta : ndarray, shape (3, m)
        From the centre to the closest point, in m (``closestPoint - cSphere``).
    bary : ndarray, shape (3, m)
        Barycentric coordinates of the closest point (a face contact: of the centre).
    barysign : ndarray of int, shape (m,)
        ``(b0 > -eps) + 2 (b1 > -eps) + 4 (b2 > -eps)``, ``eps = precision / (2 r_bound)``;
        :data:`FACE` for a face contact.
    """

    gap: NDArray[np.float64]
    delta: NDArray[np.float64]
    bary: NDArray[np.float64]
    barysign: NDArray[np.int64]


def _put_cols(a: np.ndarray, k: np.ndarray, v: np.ndarray) -> None:
    """``a[:, k] = v`` for a (3, m) array, row by row (faster than the 2-D assignment)."""
    for d in range(3):
        a[d, k] = v[d]


def _dot3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``vectorDot3D`` of (3, m) rows: ``a0 b0 + a1 b1 + a2 b2`` in that order."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def resolve_tri_sphere(mesh: TriangleMesh, tri: np.ndarray, x: np.ndarray,
                       radius: np.ndarray) -> TriContact:
    """``resolveTriSphereContactBary`` (with ``skip_inactive``) of each pair.

    Parameters
    ----------
    mesh : TriangleMesh
    tri : ndarray of int, shape (m,)
        Triangle index of each pair.
    x : ndarray, shape (3, m)
        Sphere centres in m.
    radius : ndarray, shape (m,)
        Sphere radii in m.

    Returns
    -------
    TriContact
    """
    m = tri.size
    pk = mesh.packed()
    nt = mesh.ntri
    n_flat, e_flat, len_flat = pk.nodes.reshape(-1), pk.edge_vec.reshape(-1), pk.edge_len
    len_flat = len_flat.reshape(-1)

    def at(k: np.ndarray, j: np.ndarray) -> np.ndarray:  # flat index of entry k[q] of pair j[q]
        return k * nt + tri.take(j)

    def gather(flat: np.ndarray, k: np.ndarray, i: np.ndarray) -> np.ndarray:
        # the 3-vector k[q] (node or edge) at the flat index i[q] = at(k, j)[q], (3, q)
        i = i + 2 * nt * k
        return np.stack([flat.take(i), flat.take(i + nt), flat.take(i + 2 * nt)])

    e0 = np.take(pk.edge_vec[0:3], tri, axis=1)
    e2 = np.take(pk.edge_vec[6:9], tri, axis=1)
    ap = x - np.take(pk.nodes[0:3], tri, axis=1)  # node0ToSphereCenter
    # MathExtraLiggghts::calcBaryTriCoords
    a = _dot3(ap, e0)
    b = _dot3(ap, e2)
    c = _dot3(e0, e2)
    one_min_c_sqr = 1 - c * c
    bary = np.empty((3, m))
    bary[1] = (a - b * c) / (pk.edge_len[0].take(tri) * one_min_c_sqr)
    bary[2] = (a * c - b) / (pk.edge_len[2].take(tri) * one_min_c_sqr)
    bary[0] = 1.0 - bary[1] - bary[2]
    invlen = 1.0 / (2.0 * pk.r_bound.take(tri))
    thr = -mesh.precision * invlen
    barysign = ((bary[0] > thr).astype(np.int64) + 2 * (bary[1] > thr)
                + 4 * (bary[2] > thr))
    if not barysign.all():  # LIGGGHTS: "Internal error"; the coordinates sum to 1
        raise FloatingPointError("barysign 0 in resolveTriSphereContactBary (NaN geometry)")
    # the outcome of each pair: the closest point is a node (corner), a point on an edge
    # (base node + t * edge vector) or the foot point on the face
    corner = np.full(m, -1, np.int64)  # node index of a corner outcome
    base = np.full(m, -1, np.int64)  # base node of an edge outcome
    edge = np.full(m, -1, np.int64)  # its edge
    t = np.zeros(m)  # distance from the base node along the edge
    other = np.full(m, -1, np.int64)  # the edge's other node

    sel = np.flatnonzero(_IS_EDGE.take(barysign))  # resolveEdgeContactBary
    if sel.size:
        ie = _INDEX.take(barysign.take(sel))
        ip = (ie + 1) % 3
        i_e = at(ie, sel)
        dist = _dot3(np.take(x, sel, axis=1) - gather(n_flat, ie, i_e), gather(e_flat, ie, i_e))
        before = dist < -SMALL_TRIMESH
        after = ~before & (dist > len_flat.take(i_e) + SMALL_TRIMESH)
        along = ~before & ~after
        corner[sel[before]] = ie[before]
        corner[sel[after]] = ip[after]
        s = sel[along]
        base[s], edge[s], other[s], t[s] = ie[along], ie[along], ip[along], dist[along]

    sel = np.flatnonzero(_IS_CORNER.take(barysign))  # resolveCornerContactBary
    if sel.size:
        inode = _INDEX.take(barysign.take(sel))
        corner[sel] = inode  # unless an obtuse corner finds an edge or another corner
        obtuse = pk.obtuse_index.take(tri.take(sel)) == inode
        if obtuse.any():
            o, i_node = sel[obtuse], inode[obtuse]
            ip, ipp = (i_node + 1) % 3, (i_node + 2) % 3
            node_to_p = np.take(x, o, axis=1) - gather(n_flat, i_node, at(i_node, o))
            i_pp = at(ipp, o)
            dist = _dot3(node_to_p, gather(e_flat, ipp, i_pp))
            back = dist < SMALL_TRIMESH
            on_prev = back & (dist > -len_flat.take(i_pp))
            beyond_prev = back & ~on_prev
            q = o[on_prev]
            base[q], edge[q], other[q] = i_node[on_prev], ipp[on_prev], ipp[on_prev]
            t[q] = dist[on_prev]
            corner[q] = -1
            corner[o[beyond_prev]] = ipp[beyond_prev]
            i_n = at(i_node, o)
            dist2 = _dot3(node_to_p, gather(e_flat, i_node, i_n))
            fwd = ~back & (dist2 > -SMALL_TRIMESH)
            on_next = fwd & (dist2 < len_flat.take(i_n))
            beyond_next = fwd & ~on_next
            q = o[on_next]
            base[q], edge[q], other[q] = i_node[on_next], i_node[on_next], ip[on_next]
            t[q] = dist2[on_next]
            corner[q] = -1
            corner[o[beyond_next]] = ip[beyond_next]

    closest = np.empty((3, m))
    bary_flat = bary.reshape(-1)  # a view: bary[i, j] is bary_flat[i * m + j]
    inactive = np.zeros(m, bool)
    k = np.flatnonzero(corner >= 0)
    if k.size:
        ck = corner.take(k)
        i_c = at(ck, k)
        _put_cols(closest, k, gather(n_flat, ck, i_c))
        for d in range(3):
            bary[d, k] = 0.0
        bary_flat[ck * m + k] = 1.0
        inactive[k] = ~pk.corner_active.reshape(-1).take(i_c)
    k = np.flatnonzero(edge >= 0)
    if k.size:
        bk, ek, ok = base.take(k), edge.take(k), other.take(k)
        tk = t.take(k)
        # vectorAddMultiple3D(n[base], t, edgeVec[edge], closestPoint)
        i_k = at(ek, k)
        _put_cols(closest, k, gather(n_flat, bk, at(bk, k)) + tk * gather(e_flat, ek, i_k))
        ratio = tk / len_flat.take(i_k)
        # forward along the edge from its base: 1 - t/len; backwards (the edge into the
        # base node of an obtuse corner): 1 + t/len
        b_base = np.where(ek == bk, 1.0 - ratio, 1.0 + ratio)
        bary_flat[bk * m + k] = b_base
        bary_flat[ok * m + k] = 1.0 - b_base
        bary_flat[(3 - bk - ok) * m + k] = 0.0
        inactive[k] = ~pk.edge_active.reshape(-1).take(i_k)
    k = np.flatnonzero(barysign == FACE)
    if k.size:  # resolveFaceContactBary
        sn = np.take(pk.surface_normal, tri.take(k), axis=1)
        d_norm = _dot3(sn, np.take(ap, k, axis=1))
        _put_cols(closest, k, np.take(x, k, axis=1) - sn * d_norm)
    # calcDist: delta = closestPoint - cSphere, distance = |cSphere - closestPoint|
    delta = closest - x
    dist = np.sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2])
    dist[inactive] = LARGE_TRIMESH
    return TriContact(dist - radius, delta, bary, barysign)
