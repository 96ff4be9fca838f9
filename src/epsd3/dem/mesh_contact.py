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

# barysign -> (kind, index): an edge region (1 edge) or a corner region (0 corner)
_EDGE_OF = {3: 0, 5: 2, 6: 1}
_CORNER_OF = {1: 0, 2: 1, 4: 2}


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
    nodes = mesh.nodes[tri]  # (m, 3 corners, 3 xyz)
    ev = mesh.edge_vec[tri]
    elen = mesh.edge_len[tri].T  # (3 edges, m)
    n = nodes.transpose(1, 2, 0)  # (corner, xyz, m)
    e = ev.transpose(1, 2, 0)  # (edge, xyz, m)
    ap = x - n[0]  # node0ToSphereCenter
    # MathExtraLiggghts::calcBaryTriCoords
    a = _dot3(ap, e[0])
    b = _dot3(ap, e[2])
    c = _dot3(e[0], e[2])
    one_min_c_sqr = 1 - c * c
    bary = np.empty((3, m))
    bary[1] = (a - b * c) / (elen[0] * one_min_c_sqr)
    bary[2] = (a * c - b) / (elen[2] * one_min_c_sqr)
    bary[0] = 1.0 - bary[1] - bary[2]
    invlen = 1.0 / (2.0 * mesh.r_bound[tri])
    thr = -mesh.precision * invlen
    barysign = ((bary[0] > thr).astype(np.int64) + 2 * (bary[1] > thr)
                + 4 * (bary[2] > thr))
    if np.any(barysign == 0):  # LIGGGHTS: "Internal error"; the coordinates sum to 1
        raise FloatingPointError("barysign 0 in resolveTriSphereContactBary (NaN geometry)")
    # the outcome of each pair: the closest point is a node (corner), a point on an edge
    # (base node + t * edge vector) or the foot point on the face
    corner = np.full(m, -1, np.int64)  # node index of a corner outcome
    base = np.full(m, -1, np.int64)  # base node of an edge outcome
    edge = np.full(m, -1, np.int64)  # its edge
    t = np.zeros(m)  # distance from the base node along the edge
    other = np.full(m, -1, np.int64)  # the edge's other node
    face = barysign == 7

    for sign, i_edge in _EDGE_OF.items():  # resolveEdgeContactBary
        sel = np.flatnonzero(barysign == sign)
        if not sel.size:
            continue
        ip = (i_edge + 1) % 3
        node_to_p = x[:, sel] - n[i_edge][:, sel]
        dist = _dot3(node_to_p, e[i_edge][:, sel])
        before = dist < -SMALL_TRIMESH
        after = ~before & (dist > elen[i_edge, sel] + SMALL_TRIMESH)
        along = ~before & ~after
        corner[sel[before]] = i_edge
        corner[sel[after]] = ip
        s = sel[along]
        base[s], edge[s], other[s], t[s] = i_edge, i_edge, ip, dist[along]

    for sign, i_node in _CORNER_OF.items():  # resolveCornerContactBary
        sel = np.flatnonzero(barysign == sign)
        if not sel.size:
            continue
        ip, ipp = (i_node + 1) % 3, (i_node + 2) % 3
        obtuse = mesh.obtuse_index[tri[sel]] == i_node
        corner[sel] = i_node  # unless an obtuse corner finds an edge or another corner
        if not obtuse.any():
            continue
        o = sel[obtuse]
        node_to_p = x[:, o] - n[i_node][:, o]
        dist = _dot3(node_to_p, e[ipp][:, o])
        back = dist < SMALL_TRIMESH
        on_prev = back & (dist > -elen[ipp, o])
        beyond_prev = back & ~on_prev
        base[o[on_prev]], edge[o[on_prev]], other[o[on_prev]] = i_node, ipp, ipp
        t[o[on_prev]] = dist[on_prev]
        corner[o[on_prev]] = -1
        corner[o[beyond_prev]] = ipp
        rest = ~back
        dist2 = _dot3(node_to_p, e[i_node][:, o])
        fwd = rest & (dist2 > -SMALL_TRIMESH)
        on_next = fwd & (dist2 < elen[i_node, o])
        beyond_next = fwd & ~on_next
        base[o[on_next]], edge[o[on_next]], other[o[on_next]] = i_node, i_node, ip
        t[o[on_next]] = dist2[on_next]
        corner[o[on_next]] = -1
        corner[o[beyond_next]] = ip

    closest = np.empty((3, m))
    inactive = np.zeros(m, bool)
    is_corner = corner >= 0
    if is_corner.any():
        k = np.flatnonzero(is_corner)
        closest[:, k] = nodes[k, corner[k]].T
        bary[:, k] = 0.0
        bary[corner[k], k] = 1.0
        inactive[k] = ~mesh.corner_active[tri[k], corner[k]]
    is_edge = edge >= 0
    if is_edge.any():
        k = np.flatnonzero(is_edge)
        # vectorAddMultiple3D(n[base], t, edgeVec[edge], closestPoint)
        closest[:, k] = nodes[k, base[k]].T + t[k] * ev[k, edge[k]].T
        ratio = t[k] / elen[edge[k], k]
        # forward along the edge from its base: 1 - t/len; backwards (the edge into the
        # base node of an obtuse corner): 1 + t/len
        forward = edge[k] == base[k]
        b_base = np.where(forward, 1.0 - ratio, 1.0 + ratio)
        third = 3 - base[k] - other[k]
        bary[base[k], k] = b_base
        bary[other[k], k] = 1.0 - b_base
        bary[third, k] = 0.0
        inactive[k] = ~mesh.edge_active[tri[k], edge[k]]
    if face.any():  # resolveFaceContactBary
        k = np.flatnonzero(face)
        sn = mesh.surface_normal[tri[k]].T
        d_norm = _dot3(sn, ap[:, k])
        closest[:, k] = x[:, k] - sn * d_norm
    # calcDist: delta = closestPoint - cSphere, distance = |cSphere - closestPoint|
    delta = closest - x
    diff = x - closest
    dist = np.sqrt(diff[0] * diff[0] + diff[1] * diff[1] + diff[2] * diff[2])
    dist[inactive] = LARGE_TRIMESH
    return TriContact(dist - radius, delta, bary, barysign)

