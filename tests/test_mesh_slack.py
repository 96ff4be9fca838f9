"""The build-time slack of mesh candidates (:func:`epsd3.dem.mesh_wall.distance_slack`).

A force evaluation resolves only the candidates whose particle moved farther than their
slack since the build, so the slack must never exceed how far a particle has to move before
``resolve_tri_sphere`` finds it near: checked on a smooth sheet (inactive inner edges and
corners, where the slack is the distance to what can make a contact) and on the same sheet
moving (the distance to the whole triangle).
"""

from __future__ import annotations

import numpy as np
import pytest

from epsd3.dem.mesh import TriangleMesh
from epsd3.dem.mesh_contact import resolve_tri_sphere
from epsd3.dem.mesh_wall import distance_slack


def _sheet(n: int) -> np.ndarray:
    """2 n^2 triangles over [0, 1]^2 m, a gentle wave (coplanar within the curvature)."""
    g = np.linspace(0.0, 1.0, n + 1)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([xx, yy, 0.01 * np.sin(3 * xx) * np.cos(2 * yy)], -1)
    a, b, c, d = pts[:-1, :-1], pts[1:, :-1], pts[1:, 1:], pts[:-1, 1:]
    return np.concatenate([np.stack([a, b, c], 2).reshape(-1, 3, 3),
                           np.stack([a, c, d], 2).reshape(-1, 3, 3)])


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_slack_never_hides_a_near_candidate(seed: int, moving: bool) -> None:
    rng = np.random.default_rng(seed)
    mesh = TriangleMesh(_sheet(8))
    mesh.moving = moving
    assert not mesh.edge_active.all() and not mesh.corner_active.all()
    m = 20000
    tri = rng.integers(0, mesh.ntri, m)
    centre = mesh.nodes[tri].mean(axis=1).T
    x0 = centre + rng.uniform(-0.15, 0.15, (3, m)) * np.array([[1.0], [1.0], [0.5]])
    radius = rng.uniform(0.02, 0.08, m)
    # the reach of MeshWall._slack with a contact distance factor of 1
    reach = radius * (1.0 + 1e-6) + mesh.precision + 1e-9
    slack = distance_slack(mesh, tri, x0, reach)
    step = rng.normal(size=(3, m))
    step *= rng.uniform(0.0, 0.1, m) / np.linalg.norm(step, axis=0)
    gap = resolve_tri_sphere(mesh, tri, x0 + step, radius).gap
    near = gap <= 0.0
    assert near.sum() > 500 and (slack > 0.0).sum() > 500  # both sides are exercised
    # a near candidate moved at least its slack (the bound is a distance, 1-Lipschitz)
    assert (slack[near] <= np.linalg.norm(step, axis=0)[near]).all()
    if not moving:  # inactive edges make it strictly tighter than the whole triangle's
        whole = TriangleMesh(_sheet(8))
        whole.moving = True
        assert (slack > distance_slack(whole, tri, x0, reach) + 1e-3).sum() > 100
