"""ASCII STL files of simple shapes for the mesh decks of the tests (shared by the generators).

Every coordinate is written with 17 significant digits (``%.17g``), so LIGGGHTS (``fix
mesh/surface``, which reads ASCII STL with ``atof``) and epsd3 (trimesh, float64 for ASCII)
read the same doubles. The facet normals are written as ``0 0 0``: neither program reads them
(LIGGGHTS computes each triangle's normal from its corners, in the order written).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from epsd3 import libm

Triangle = Sequence[Sequence[float]]


def stl_text(triangles: Iterable[Triangle], name: str = "epsd3") -> str:
    """The ASCII STL text of ``triangles`` (each three corners (x, y, z) in m)."""
    lines = [f"solid {name}"]
    for tri in triangles:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += ["      vertex " + " ".join(f"{float(c):.17g}" for c in corner)
                  for corner in tri]
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def plane(half: float, z: float = 0.0) -> list[Triangle]:
    """A square ``[-half, half]^2`` at height ``z`` as two triangles, normals up (+z)."""
    a, b, c, d = (-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)
    return [(a, b, c), (a, c, d)]


def cylinder(radius: float, length: float, segments: int, *, closed: bool = True
             ) -> list[Triangle]:
    """A cylinder about the y axis from ``y = -length/2`` to ``length/2``: ``segments``
    quadrilaterals of the mantle (two triangles each), normals pointing inwards, and with
    ``closed`` the two end discs as fans about their centres."""
    phi = 2.0 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * libm.cos(phi), radius * libm.sin(phi)], axis=1)
    y0, y1 = -0.5 * length, 0.5 * length
    tris: list[Triangle] = []
    for k in range(segments):
        (x0, z0), (x1, z1) = ring[k], ring[(k + 1) % segments]
        p, q, r, s = (x0, y0, z0), (x1, y0, z1), (x1, y1, z1), (x0, y1, z0)
        tris += [(p, q, r), (p, r, s)]
        if closed:
            tris += [((0.0, y0, 0.0), q, p), ((0.0, y1, 0.0), s, r)]
    return tris


def write_stl(path: str | Path, triangles: Iterable[Triangle]) -> Path:
    """Write ``triangles`` as ASCII STL to ``path``; return it."""
    out = Path(path)
    out.write_text(stl_text(triangles))
    return out
