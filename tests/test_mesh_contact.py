"""The sphere-triangle contact (:mod:`epsd3.dem.mesh_contact`) and the mesh's topology.

The vectorised ``resolve_tri_sphere`` is checked against a scalar transliteration of
LIGGGHTS' ``TriMesh::resolveTriSphereContactBary`` (plain floats, one pair at a time, the
branches as ``tri_mesh_I.h`` has them; sharing no code with the kernel) for identical bits,
and against a brute-force distance to the whole triangle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_contact import LARGE_TRIMESH, resolve_tri_sphere
from epsd3.errors import InputError

SMALL = 1.0e-10


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _dist(cs, cp):
    delta = _sub(cp, cs)
    d = math.sqrt((cs[0] - cp[0]) * (cs[0] - cp[0]) + (cs[1] - cp[1]) * (cs[1] - cp[1])
                  + (cs[2] - cp[2]) * (cs[2] - cp[2]))
    return d, delta


def _add_mult(v1, f, v2):
    return (v1[0] + f * v2[0], v1[1] + f * v2[1], v1[2] + f * v2[2])


def scalar_contact(mesh: TriangleMesh, t: int, p, r: float):
    """resolveTriSphereContactBary(skip_inactive=true) for one pair, line by line."""
    n = [tuple(float(c) for c in mesh.nodes[t, k]) for k in range(3)]
    ev = [tuple(float(c) for c in mesh.edge_vec[t, k]) for k in range(3)]
    ln = [float(c) for c in mesh.edge_len[t]]
    ea, ca = mesh.edge_active[t], mesh.corner_active[t]
    ap = _sub(p, n[0])
    a, b, c = _dot(ap, ev[0]), _dot(ap, ev[2]), _dot(ev[0], ev[2])
    om = 1 - c * c
    bary = [0.0, 0.0, 0.0]
    bary[1] = (a - b * c) / (ln[0] * om)
    bary[2] = (a * c - b) / (ln[2] * om)
    bary[0] = 1.0 - bary[1] - bary[2]
    invlen = 1.0 / (2.0 * float(mesh.r_bound[t]))
    eps = -mesh.precision * invlen
    sign = (bary[0] > eps) + 2 * (bary[1] > eps) + 4 * (bary[2] > eps)
    obtuse_node = int(mesh.obtuse_index[t])

    def edge(i):
        ip, ipp = (i + 1) % 3, (i + 2) % 3
        d_from = _dot(_sub(p, n[i]), ev[i])
        if d_from < -SMALL:
            if not ca[i]:
                return LARGE_TRIMESH, None
            bary[:] = [0.0] * 3
            bary[i] = 1.0
            return _dist(p, n[i])
        if d_from > ln[i] + SMALL:
            if not ca[ip]:
                return LARGE_TRIMESH, None
            bary[:] = [0.0] * 3
            bary[ip] = 1.0
            return _dist(p, n[ip])
        if not ea[i]:
            return LARGE_TRIMESH, None
        cp = _add_mult(n[i], d_from, ev[i])
        bary[ipp] = 0.0
        bary[i] = 1.0 - d_from / ln[i]
        bary[ip] = 1.0 - bary[i]
        return _dist(p, cp)

    def corner(i):
        ip, ipp = (i + 1) % 3, (i + 2) % 3
        if obtuse_node == i:
            to_p = _sub(p, n[i])
            d_from = _dot(to_p, ev[ipp])
            if d_from < SMALL:
                if d_from > -ln[ipp]:
                    if not ea[ipp]:
                        return LARGE_TRIMESH, None
                    cp = _add_mult(n[i], d_from, ev[ipp])
                    bary[ip] = 0.0
                    bary[i] = 1.0 + d_from / ln[ipp]
                    bary[ipp] = 1.0 - bary[i]
                    return _dist(p, cp)
                if not ca[ipp]:
                    return LARGE_TRIMESH, None
                bary[:] = [0.0] * 3
                bary[ipp] = 1.0
                return _dist(p, n[ipp])
            d_from = _dot(to_p, ev[i])
            if d_from > -SMALL:
                if d_from < ln[i]:
                    if not ea[i]:
                        return LARGE_TRIMESH, None
                    cp = _add_mult(n[i], d_from, ev[i])
                    bary[ipp] = 0.0
                    bary[i] = 1.0 - d_from / ln[i]
                    bary[ip] = 1.0 - bary[i]
                    return _dist(p, cp)
                if not ca[ip]:
                    return LARGE_TRIMESH, None
                bary[:] = [0.0] * 3
                bary[ip] = 1.0
                return _dist(p, n[ip])
        if not ca[i]:
            return LARGE_TRIMESH, None
        bary[:] = [0.0] * 3
        bary[i] = 1.0
        return _dist(p, n[i])

    if sign == 7:
        sn = tuple(float(c) for c in mesh.surface_normal[t])
        dn = _dot(sn, ap)
        tmp = (sn[0] * dn, sn[1] * dn, sn[2] * dn)
        d, delta = _dist(p, _sub(p, tmp))
    elif sign in (3, 5, 6):
        d, delta = edge({3: 0, 5: 2, 6: 1}[sign])
    else:
        d, delta = corner({1: 0, 2: 1, 4: 2}[sign])
    return d - r, delta, tuple(bary), sign


def _brute_distance(nodes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Distance (m) from the points x (3, m) to the whole triangles nodes (m, 3, 3)."""
    p = x.T
    a, b, c = nodes[:, 0], nodes[:, 1], nodes[:, 2]
    nrm = np.cross(b - a, c - a)
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    h = np.einsum("ij,ij->i", p - a, nrm)
    foot = p - h[:, None] * nrm
    inside = np.ones(len(p), bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(v - u, foot - u), nrm) >= 0
    best = np.where(inside, np.abs(h), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        d = v - u
        s = np.clip(np.einsum("ij,ij->i", p - u, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(p - (u + s[:, None] * d), axis=1))
    return best


def _random_mesh(seed: int, k: int = 12) -> TriangleMesh:
    """k separate random triangles (all edges and corners active), some obtuse."""
    rng = np.random.default_rng(seed)
    nodes = rng.uniform(-0.01, 0.01, (k, 3, 3)) + rng.uniform(-0.1, 0.1, (k, 1, 3)) * 10
    return TriangleMesh(nodes, curvature_tolerant=True)


@pytest.mark.parametrize("seed", range(6))
def test_kernel_is_the_transliteration(seed: int) -> None:
    """Every output of every pair is the scalar LIGGGHTS transliteration's, to the bit: face,
    edge and corner regions (obtuse ones included), active and inactive features."""
    mesh = _random_mesh(seed)
    rng = np.random.default_rng(100 + seed)
    m = 3000
    tri = rng.integers(0, mesh.ntri, m)
    x = (mesh.center[tri] + rng.normal(0.0, 0.012, (m, 3))).T
    radius = rng.uniform(0.001, 0.01, m)
    if seed % 2:  # some features inactive
        mesh.edge_active[:] = rng.random(mesh.edge_active.shape) < 0.6
        mesh.corner_active[:] = rng.random(mesh.corner_active.shape) < 0.6
        mesh.touched()
    res = resolve_tri_sphere(mesh, tri, x, radius)
    signs = set()
    for k in range(m):
        gap, delta, bary, sign = scalar_contact(mesh, int(tri[k]), tuple(x[:, k]),
                                                float(radius[k]))
        signs.add(sign)
        assert res.barysign[k] == sign
        assert res.gap[k] == gap
        if delta is not None:
            assert tuple(res.delta[:, k]) == delta
            assert tuple(res.bary[:, k]) == bary
    assert signs == {1, 2, 3, 4, 5, 6, 7}


@pytest.mark.parametrize("seed", range(3))
def test_gap_against_brute_force(seed: int) -> None:
    """With every feature active, the distance is the true distance to the triangle except
    where LIGGGHTS' corner regions of an obtuse node 0 or 1 measure to the node instead
    (never shorter than the true distance: gap >= true distance - R)."""
    mesh = _random_mesh(seed, 20)
    rng = np.random.default_rng(seed)
    m = 5000
    tri = rng.integers(0, mesh.ntri, m)
    x = (mesh.center[tri] + rng.normal(0.0, 0.015, (m, 3))).T
    res = resolve_tri_sphere(mesh, tri, x, np.zeros(m))
    true = _brute_distance(mesh.nodes[tri], x)
    scale = mesh.r_bound.max()
    assert np.all(res.gap >= true - 1e-12 * scale)  # float64 round-off of lengths ~1 cm
    # the regions where LIGGGHTS may not find the closest point: corner regions of an
    # obtuse angle it does not mark (the angle at node 0 or 1)
    dots = np.einsum("tkc,tkc->tk", mesh.edge_vec, mesh.edge_vec[:, [2, 0, 1]])
    obtuse_unmarked = (dots[:, :2] > 0).any(axis=1)
    exact = ~(obtuse_unmarked[tri] & np.isin(res.barysign, (1, 2, 4)))
    assert np.allclose(res.gap[exact], true[exact], rtol=0, atol=1e-12 * scale)
    assert (~exact).sum() > 0 and np.any(res.gap[~exact] > true[~exact] + 1e-6)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(1e-4, 0.02))
def test_gap_is_never_below_the_true_distance(seed: int, radius: float) -> None:
    """For any triangle (any shape the quality checks accept) and any sphere, LIGGGHTS' gap is
    at least the true distance minus R (it may be more: an inactive feature, an obtuse node 0
    or 1), so a contact it reports is a true one."""
    rng = np.random.default_rng(seed)
    nodes = rng.uniform(-0.01, 0.01, (1, 3, 3))
    mesh = TriangleMesh(nodes, curvature_tolerant=True)
    x = rng.uniform(-0.03, 0.03, (3, 300))
    res = resolve_tri_sphere(mesh, np.zeros(300, np.int64), x, np.full(300, radius))
    true = _brute_distance(np.repeat(mesh.nodes, 300, axis=0), x)
    assert np.all(res.gap >= true - radius - 1e-15)  # round-off of 1 cm lengths


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(0, 2))
def test_relabelling(seed: int, shift: int) -> None:
    """Rotating the node labels of a triangle without an obtuse angle changes nothing but the
    round-off: the same gap (to 1e-12 of the size) and the same closest point."""
    rng = np.random.default_rng(seed)
    while True:
        nodes = rng.uniform(-0.01, 0.01, (1, 3, 3))
        mesh = TriangleMesh(nodes, curvature_tolerant=True)
        if (mesh._angle_dots < -0.05).all():  # every angle acute (LIGGGHTS marks node 2 only)
            break
    turned = TriangleMesh(np.roll(nodes, shift, axis=1), curvature_tolerant=True)
    x = rng.uniform(-0.03, 0.03, (3, 200))
    tri = np.zeros(200, np.int64)
    a = resolve_tri_sphere(mesh, tri, x, np.full(200, 0.002))
    b = resolve_tri_sphere(turned, tri, x, np.full(200, 0.002))
    # round-off of lengths ~1 cm (1e-14 m); barycentric coordinates divide by edge lengths
    # and 1 - c^2, so their round-off is relative to 1 / sin of the smallest angle
    assert np.allclose(a.gap, b.gap, rtol=0, atol=1e-14)
    assert np.allclose(a.delta, b.delta, rtol=0, atol=1e-14)
    assert np.allclose(np.roll(a.bary, shift, axis=0), b.bary, rtol=0, atol=1e-9)


# ---------------------------------------------------------------------- topology
def _square(z_corner: float = 0.0) -> np.ndarray:
    a, b, c, d = (0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, z_corner)
    return np.array([[a, b, c], [a, c, d]], float)


def test_flat_square_topology() -> None:
    """Two coplanar triangles: the shared diagonal inactive in both; each shared node active
    in the element of the larger id only (the diagonal, seen from both elements, is two
    parallel edges with the same far end: not colinear edges)."""
    m = TriangleMesh(_square())
    assert m.edge_active.tolist() == [[True, True, False], [False, True, True]]
    assert m.corner_active.tolist() == [[False, True, False], [True, True, True]]
    assert m.n_neighs.tolist() == [1, 1] and m.neigh_faces[:, 0].tolist() == [1, 0]
    assert m.coplanar_pairs.tolist() == [[0, 1], [1, 0]]
    assert m.area.tolist() == [0.5, 0.5]


def test_folded_square_topology() -> None:
    """Folded along the diagonal: the shared edge is active in the larger id only, and the
    two are not coplanar."""
    m = TriangleMesh(_square(0.5))
    assert m.edge_active.tolist() == [[True, True, False], [True, True, True]]
    assert m.coplanar_pairs.size == 0


def test_fold_within_curvature_is_coplanar() -> None:
    """A fold of 1 degree is coplanar with ``curvature 2`` (degrees), not with the default."""
    z = math.tan(math.radians(1.0)) * math.sqrt(0.5)
    assert TriangleMesh(_square(z)).coplanar_pairs.size == 0
    bent = TriangleMesh(_square(z), curvature=2.0)
    assert bent.coplanar_pairs.tolist() == [[0, 1], [1, 0]]
    assert not bent.edge_active[0, 2] and not bent.edge_active[1, 0]


def test_skewed_and_overlapping_counts() -> None:
    """The counts LIGGGHTS warns of: an element with a 0.3 degree angle is skewed (soft limit
    0.5 degrees, accepted with ``curvature_tolerant``); two coplanar elements folded onto
    each other across their shared edge overlap."""
    thin = np.array([[(0, 0, 0), (1, 0, 0), (0.5, math.tan(math.radians(0.3)) * 0.5, 0)]])
    assert TriangleMesh(thin, curvature_tolerant=True).n_skewed == 1
    assert TriangleMesh(_square()).n_skewed == 0
    a, b, c, d = (0, 0, 0), (1, 0, 0), (1, 1, 0), (0.9, 0.2, 0)
    folded = TriangleMesh(np.array([[a, b, c], [a, c, d]], float))
    assert folded.n_overlapping == 1 and TriangleMesh(_square()).n_overlapping == 0
    assert folded.edge_active[0, 2] != folded.edge_active[1, 0]  # overlapping: one active


def test_straight_edge_node_is_inactive() -> None:
    """A node in the middle of a straight boundary (two colinear edges): inactive in every
    element, as a contact there belongs to the edge."""
    a, b, c, d, e = (0, 0, 0), (1, 0, 0), (2, 0, 0), (1, 1, 0), (0, 1, 0)
    m = TriangleMesh(np.array([[a, b, d], [b, c, d], [a, d, e]], float))
    k0 = m.nodes[0].tolist().index([1.0, 0.0, 0.0])
    k1 = m.nodes[1].tolist().index([1.0, 0.0, 0.0])
    assert not m.corner_active[0, k0] and not m.corner_active[1, k1]


def test_exclusions_and_coincident_nodes() -> None:
    """The exclusion list skips the elements at its lines; an element with two equal nodes
    (within ``precision``) is dropped silently, as LIGGGHTS' reader drops it; ids count the
    kept elements."""
    nodes = np.concatenate([_square(), _square() + 2.0,
                            [[(5, 5, 5), (5, 5, 5 + 1e-9), (6, 5, 5)]]])
    m = TriangleMesh(nodes, line_numbers=[3, 10, 17, 24, 31], exclusions=[10, 17])
    assert m.line_numbers.tolist() == [3, 24] and m.ids.tolist() == [0, 1]
    # a number matching no element stops the list there (LIGGGHTS compares with one entry)
    m = TriangleMesh(nodes, line_numbers=[3, 10, 17, 24, 31], exclusions=[4, 17])
    assert m.line_numbers.tolist() == [3, 10, 17, 24]


@pytest.mark.parametrize("bad, words", [
    (np.array([[(0, 0, 0), (1, 0, 0), (2, 0, 1e-9)]]), "element 0 (line 1)"),
    (np.array([[(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 0, 0), (1, 0, 0), (np.nan, 1, 0)]]),
     "element 1 (line 2) has a node that is NaN"),
    (np.concatenate([_square(), _square()]), "are duplicate"),
    (np.array([[(0, 0, 0), (1e-5, 0, 0), (0, 1e-5, 0)]]), "dimensions too small"),
])
def test_bad_mesh(bad: np.ndarray, words: str) -> None:
    """A degenerate element, a NaN node, duplicates, a mesh too small: an InputError naming
    the element (and its line) with LIGGGHTS' words."""
    with pytest.raises(InputError, match=words.replace("(", r"\(").replace(")", r"\)")):
        TriangleMesh(bad)


def test_large_mesh_sets_up_fast_and_right() -> None:
    """5,000 triangles of a wavy sheet: every interior edge and node inactive or owned once
    (the sheet's curvature is below 0.26 degrees nowhere, so edges are active in one of the
    two elements)."""
    n = 50
    g = np.linspace(0.0, 1.0, n + 1)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([xx, yy, 0.1 * np.sin(3 * xx) * np.cos(2 * yy)], -1)
    tris = []
    for a in range(n):
        for b in range(n):
            tris += [[pts[a, b], pts[a + 1, b], pts[a + 1, b + 1]],
                     [pts[a, b], pts[a + 1, b + 1], pts[a, b + 1]]]
    m = TriangleMesh(np.array(tris))
    assert m.ntri == 5000
    interior = 3 * 5000 - 4 * n  # shared edges counted in both elements
    assert int(m.edge_active.sum()) <= 4 * n + interior // 2
    assert int(m.n_neighs.sum()) == interior
