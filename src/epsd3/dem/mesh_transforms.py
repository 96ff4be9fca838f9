"""The ``scale``, ``move`` and ``rotate`` keywords of ``fix mesh/surface``, in LIGGGHTS'
arithmetic.

``FixMesh::FixMesh`` applies each keyword to the nodes when it reads it, in the order of the
command (so ``move 1 0 0 scale 2`` moves by 2 in all), through ``MultiNodeMesh``
(``src/multi_node_mesh_I.h``):

``scale F``
    every coordinate times ``F`` (``MultiNodeMesh::scale``).
``move DX DY DZ``
    every node plus the vector (``MultiNodeMesh::move(vecIncremental)``).
``rotate axis AX AY AZ angle PHI``
    about the axis through the origin by ``PHI`` degrees, turned into radians with
    LIGGGHTS' own ``PHI*3.14159265/180.0``; the quaternion ``(cos(a/2), n sin(a/2))`` of the
    axis scaled by ``1/|axis|`` turns each node as ``q (0, x) q*`` (``vec_quat_rotate``,
    ``MathExtra::quatquat``), operation for operation; an axis shorter than 1e-5 is refused.

Every function works on a ``(n, 3, 3)`` array of nodes in place and returns it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DEG_TO_RAD_LIGGGHTS", "move_nodes", "quaternion_product", "rotate_nodes",
           "rotation_quaternion", "scale_nodes", "turn"]

#: ``FixMesh::rotateMesh``'s pi (eight digits, not ``M_PI``).
DEG_TO_RAD_LIGGGHTS = 3.14159265
#: ``FixMesh::rotateMesh``: the shortest rotation axis it accepts.
MIN_AXIS = 1e-5


def scale_nodes(nodes: np.ndarray, factor: float) -> np.ndarray:
    """``scale F``: every coordinate times ``factor``."""
    nodes *= factor
    return nodes


def move_nodes(nodes: np.ndarray, delta: tuple[float, float, float]) -> np.ndarray:
    """``move DX DY DZ``: every node plus ``delta`` (m)."""
    nodes += np.asarray(delta, dtype=np.float64)
    return nodes


def rotation_quaternion(axis: tuple[float, float, float], degrees: float) -> np.ndarray:
    """The quaternion ``FixMesh::rotateMesh`` builds for ``rotate axis ... angle ...``.

    Parameters
    ----------
    axis : tuple of float
        Axis direction (any length >= :data:`MIN_AXIS`).
    degrees : float
        Angle in degrees (right-handed about ``axis``).

    Returns
    -------
    numpy.ndarray, shape (4,)
        ``(w, x, y, z)``.
    """
    a = np.asarray(axis, dtype=np.float64)
    mag = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    inv = 1.0 / mag  # vectorScalarDiv3D multiplies by the reciprocal
    angle = degrees * DEG_TO_RAD_LIGGGHTS / 180.0
    half = math.sin(angle * 0.5)
    return np.array([math.cos(angle * 0.5), inv * a[0] * half, inv * a[1] * half,
                     inv * a[2] * half])


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``MathExtra::quatquat``: ``a b`` of quaternions ``(..., 4)``, term for term."""
    a0, a1, a2, a3 = (a[..., k] for k in range(4))
    b0, b1, b2, b3 = (b[..., k] for k in range(4))
    return np.stack([a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
                     a0 * b1 + b0 * a1 + a2 * b3 - a3 * b2,
                     a0 * b2 + b0 * a2 + a3 * b1 - a1 * b3,
                     a0 * b3 + b0 * a3 + a1 * b2 - a2 * b1], axis=-1)


def turn(vectors: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``MathExtraLiggghts::vec_quat_rotate``: ``vectors`` (..., 3) turned in place by the
    quaternion ``q`` as ``q (0, v) q*``."""
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    vec = np.concatenate([np.zeros((*vectors.shape[:-1], 1)), vectors], axis=-1)
    turned = quaternion_product(quaternion_product(q, vec), conj)
    vectors[...] = turned[..., 1:]
    return vectors


def rotate_nodes(nodes: np.ndarray, axis: tuple[float, float, float],
                 degrees: float) -> np.ndarray:
    """``rotate axis AX AY AZ angle PHI``: every node turned by :func:`rotation_quaternion`
    (:func:`turn`)."""
    return turn(nodes, rotation_quaternion(axis, degrees))
