"""The insertion face of ``fix insert/stream``: random points on a mesh, as LIGGGHTS draws them.

Mirrors what LIGGGHTS 3.8.0's ``fix insert/stream`` asks of its ``insertion_face`` (a ``fix
mesh/surface``), in a serial run (the face is not parallelised, so it has no ghost triangles):

- the triangles' areas (:attr:`~epsd3.dem.mesh.TriangleMesh.area`, ``TriMesh::calcArea``)
  summed in element order into ``areaAcc`` (``SurfaceMesh::recalcLocalSurfProperties``), and
  the unit normal of the first triangle, which is the normal of the whole face;
- whether the face is planar (``SurfaceMesh::isPlanar``): every pair of neighbours across an
  edge has normals parallel within ``curvature`` (``areCoplanarNeighs``, a strict ``>``);
- a random point (``TriMesh::generateRandomOwnedGhost``): a triangle by area (one number
  times the face's area, searched in ``areaAcc``: ``searchElementByAreaAcc``), then
  barycentric numbers ``u, v`` drawn in pairs until ``u + v <= 1``, the point ``(1 - u - v)
  n0 + v n1 + u n2``. Every number comes from the mesh's own ``RanPark``, seed 179424799
  (``MultiNodeMesh``), one per ``fix mesh/surface``, which nothing else draws from;
- whether a point lies on a triangle, within ``SMALL_TRIMESH`` (``TriMesh::isInElement``);
- for ``all_in yes`` on a ``mesh/surface/planar`` (``TriMeshPlanar``): per triangle the six
  active edges LIGGGHTS lists as nearest (``buildEdgeLists``, its replacement rule kept: once
  six are listed, each later edge replaces the farthest, nearer or not) and a random point
  drawn again, up to 500 times, while it is nearer than a radius to one of them
  (``generateRandomOwnedGhostWithin``, ``SurfaceMesh::edgePointDist``).

The arithmetic is LIGGGHTS', operation for operation, so the points are its bits.
"""

from __future__ import annotations

import numpy as np

from epsd3.dem.mesh import TriangleMesh
from epsd3.liggghts.random_numbers import ParkMiller

__all__ = ["MESH_SEED", "InsertionFace"]

#: The seed of every mesh's generator (``MultiNodeMesh``: "big prime #").
MESH_SEED = 179424799
#: ``SMALL_TRIMESH``: the round-off margin of ``isInElement``.
SMALL_TRIMESH = 1.0e-10
#: Draws made at once while looking for the points' numbers (grown while short).
_BATCH = 64
#: Up to this many points are drawn one number at a time (cheaper than a batch).
_ONE_AT_A_TIME = 8
#: ``MAXTRY_WITHIN``: the attempts of ``generateRandomOwnedGhostWithin``.
MAXTRY_WITHIN = 500
#: The edges listed per triangle (``2 * NUM_NODES``) and the distance of an empty slot.
_LISTED, _INIT_LARGE = 6, 1e8


class InsertionFace:
    """A triangle mesh used as an insertion face.

    Parameters
    ----------
    mesh : TriangleMesh
        The mesh of the ``fix mesh/surface`` (its nodes in m, in LIGGGHTS' element order).
    random : ParkMiller, optional
        The mesh's generator (shared by every insertion through the same mesh); a new one
        seeded with :data:`MESH_SEED` by default.

    Attributes
    ----------
    nodes : numpy.ndarray, shape (ntri, 3, 3)
        The mesh's nodes, m.
    area_acc : numpy.ndarray, shape (ntri,)
        The running sum of the areas in element order (``areaAcc``), m^2.
    total_area : float
        ``areaMeshOwned() + areaMeshGhost()``: the last running sum (no ghosts), m^2.
    normal : numpy.ndarray, shape (3,)
        The unit normal of the first triangle (``surfaceNorm(0)``).
    planar : bool
        ``isPlanar()``.
    lo, hi : numpy.ndarray, shape (3,)
        The bounding box of the nodes (``getGlobalBoundingBox``), m.
    """

    def __init__(self, mesh: TriangleMesh, random: ParkMiller | None = None) -> None:
        self.mesh = mesh
        self._edges: tuple[list, list, list] | None = None
        self.nodes = np.ascontiguousarray(mesh.nodes, dtype=np.float64)
        self.random = ParkMiller(MESH_SEED) if random is None else random
        self.area_acc = np.cumsum(mesh.area)  # sequential, as areaAcc(i) += areaAcc(i - 1)
        self.total_area = float(self.area_acc[-1])
        self.normal = np.array(mesh.surface_normal[0], np.float64)
        n = mesh.surface_normal
        i, k = np.nonzero(mesh.neigh_faces >= 0)
        j = mesh.neigh_faces[i, k]
        dot = n[i, 0] * n[j, 0] + n[i, 1] * n[j, 1] + n[i, 2] * n[j, 2]
        self.planar = bool(np.all(np.abs(dot) > mesh.curvature_cos))
        flat = self.nodes.reshape(-1, 3)
        self.lo, self.hi = flat.min(axis=0), flat.max(axis=0)

    def points(self, n: int) -> np.ndarray:
        """``n`` random points of the face (``generateRandomOwnedGhost`` n times), (3, n) m.

        The generator ends where ``n`` one-at-a-time calls leave it. A few points (an
        insertion's attempts) are drawn one number at a time; many (the insertion fraction's
        ``ntry_mc``) in batches, the pairs ``u, v`` rejected at once, and the state then set
        back to just after the last number used.
        """
        rng = self.random
        if n <= _ONE_AT_A_TIME:
            area, us, vs = [], [], []
            for _ in range(n):
                area.append(rng.uniform())
                while True:
                    u, v = rng.uniform(), rng.uniform()
                    if not u + v > 1.0:
                        break
                us.append(u)
                vs.append(v)
            r, u, v = np.array(area), np.array(us), np.array(vs)
        else:
            start, draws = rng.seed, np.zeros(0)
            while True:
                draws = np.concatenate([draws, rng.uniforms(max(_BATCH, 6 * n + 16))])
                found = self._parse(draws, n)
                if found is not None:
                    break
            first, pair = found
            rng.seed = start
            rng.skip(int(pair[-1]) + 2)
            r, u, v = draws[first], draws[pair], draws[pair + 1]
        tri = np.searchsorted(self.area_acc, r * self.total_area, side="left")
        self._last = int(tri[-1]) if n else -1
        b0 = 1.0 - u - v
        corner = self.nodes[tri]  # (n, 3 corners, 3)
        return (b0[:, None] * corner[:, 0] + v[:, None] * corner[:, 1]
                + u[:, None] * corner[:, 2]).T.copy()

    @staticmethod
    def _parse(draws: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray] | None:
        """Where the numbers of ``n`` points are in ``draws``: the index of each triangle's
        number and of its accepted ``u`` (``v`` follows); None if ``draws`` is too short."""
        size = draws.size - 1  # a pair may start at 0 .. size - 1
        ok = np.flatnonzero(~(draws[:-1] + draws[1:] > 1.0))  # pairs (u, v) with u + v <= 1
        accepted = np.full(size + 2, -1, np.int64)  # the first accepted pair at j, j + 2, ...
        for p in (0, 1):
            same, at = ok[ok % 2 == p], np.arange(p, size, 2)
            where = np.searchsorted(same, at)
            accepted[at] = np.where(where < same.size, same[np.minimum(where, same.size - 1)]
                                    if same.size else -1, -1)
        table = accepted.tolist()
        first, pair = [0] * n, [0] * n
        s = 0
        for k in range(n):
            j = table[s + 1] if s + 1 < size else -1
            if j < 0:
                return None
            first[k], pair[k] = s, j
            s = j + 2
        return np.array(first, np.int64), np.array(pair, np.int64)

    def on_surface(self, x: np.ndarray) -> np.ndarray:
        """``SurfaceMesh::isOnSurface`` of points (3, m): on any triangle (``isInElement``)."""
        out = np.zeros(x.shape[1], bool)
        for node in self.nodes:
            v0, v1 = node[2] - node[0], node[1] - node[0]
            v2 = x - node[0][:, None]
            dot00 = v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]
            dot01 = v0[0] * v1[0] + v0[1] * v1[1] + v0[2] * v1[2]
            dot11 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]
            dot02 = v0[0] * v2[0] + v0[1] * v2[1] + v0[2] * v2[2]
            dot12 = v1[0] * v2[0] + v1[1] * v2[1] + v1[2] * v2[2]
            inv = 1.0 / (dot00 * dot11 - dot01 * dot01)
            u = (dot11 * dot02 - dot01 * dot12) * inv
            v = (dot00 * dot12 - dot01 * dot02) * inv
            out |= (u > -SMALL_TRIMESH) & (v > -SMALL_TRIMESH) & (u + v < 1.0 + SMALL_TRIMESH)
        return out

    # ------------------------------------------------------------------ all_in (planar faces)
    def _edge_point_distance(self, i: int, edge: int, p: list[float]) -> float:
        """``SurfaceMesh::edgePointDist``: from edge ``edge`` of triangle ``i`` to ``p`` (m)."""
        m = self.mesh
        node = self.nodes[i, edge].tolist()
        d = [p[0] - node[0], p[1] - node[1], p[2] - node[2]]
        vec = m.edge_vec[i, edge].tolist()
        dot = vec[0] * d[0] + vec[1] * d[1] + vec[2] * d[2]
        if dot < 0:
            return float(np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
        if dot > float(m.edge_len[i, edge]):
            node = self.nodes[i, (edge + 1) % 3].tolist()
            d = [p[0] - node[0], p[1] - node[1], p[2] - node[2]]
            return float(np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
        n = m.edge_norm[i, edge].tolist()
        return abs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2])

    def _edge_lists(self) -> tuple[list, list, list]:
        """``TriMeshPlanar::buildEdgeLists``: per triangle its listed active edges (triangle,
        edge) and the smallest of their distances (``minActiveEdgeDist``)."""
        if self._edges is None:
            active = self.mesh.edge_active.tolist()
            nodes = self.nodes.tolist()
            listed, nearest = [], []
            for i in range(len(nodes)):
                dist, slots = [_INIT_LARGE] * _LISTED, [(-1, -1)] * _LISTED
                count = 0
                for j in range(len(nodes)):
                    if not any(active[j]):
                        continue
                    for i_edge in range(3):
                        for j_edge in range(3):
                            if not active[j][j_edge]:
                                continue
                            d = self._edge_point_distance(i, i_edge, nodes[j][j_edge])
                            at = count if count < _LISTED else dist.index(max(dist))
                            slots[at], dist[at] = (j, j_edge), d
                            count += 1
                listed.append([slot for slot in slots if slot[0] >= 0])
                nearest.append(min(dist))
            self._edges = listed, nearest, active
        return self._edges

    def point_within(self, delta: float) -> tuple[np.ndarray, bool]:
        """``generateRandomOwnedGhostWithin``: a random point at least ``delta`` (m) from the
        listed active edges of its triangle, (3,); False when 500 attempts were made (LIGGGHTS
        then warns, and keeps the last point)."""
        listed, nearest, _ = self._edge_lists()
        ntry = 0
        while ntry < MAXTRY_WITHIN:
            ntry += 1
            pos = self.points(1)[:, 0]
            tri = self._last
            far = True
            if nearest[tri] < delta:
                p = pos.tolist()
                for j, edge in listed[tri]:
                    if min(2.0 * delta, self._edge_point_distance(j, edge, p)) < delta:
                        far = False
                        break
            if far:
                break
        return pos, ntry < MAXTRY_WITHIN
