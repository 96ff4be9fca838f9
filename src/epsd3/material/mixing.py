"""The per-type-pair quantities LIGGGHTS derives from the material tables.

Effective Young's and shear moduli and the damping factor beta are functions of the per-type
tables, computed with the floating-point operations of ``src/global_properties.cpp`` in their
order, so that the values are bit-identical to LIGGGHTS'. :func:`rolling_stiffness_name` says
which table the epsd3 stiffness prefactor is read from.
:class:`~epsd3.material.properties.PropertyRegistry` calls them on its tables
(:meth:`~epsd3.material.properties.PropertyRegistry.youngs_effective`, ...).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from epsd3.errors import PropertyError
from epsd3.laws.rolling import LIGGGHTS_ROLLING_STIFFNESS
from epsd3.material.requirements import DOCUMENTED_ROLLING_STIFFNESS
from epsd3.material.table import Property

__all__ = ["beta", "rolling_stiffness_name", "shear_effective", "youngs_effective"]


def youngs_effective(y: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Effective Young's modulus Y* per type pair.

    Parameters
    ----------
    y : numpy.ndarray
        Shape (n,): youngsModulus of types 1..n, in Pa (SI).
    nu : numpy.ndarray
        Shape (n,): poissonsRatio of types 1..n (dimensionless).

    Returns
    -------
    numpy.ndarray
        Shape (n, n), in Pa: ``Y*_ab = 1 / ((1 - nu_a^2)/Y_a + (1 - nu_b^2)/Y_b)``.

    Notes
    -----
    Same floating-point operations in the same order as ``createYeff`` in
    ``src/global_properties.cpp`` (spec 3.1), so the values are bit-identical.
    """
    a = (1.0 - nu**2) / y
    return 1.0 / (a[:, None] + a[None, :])


def shear_effective(y: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Effective shear modulus G* per type pair.

    Parameters
    ----------
    y, nu : numpy.ndarray
        As for :func:`youngs_effective`: youngsModulus (Pa) and poissonsRatio of types 1..n.

    Returns
    -------
    numpy.ndarray
        Shape (n, n), in Pa:
        ``G*_ab = 1 / (2(2 - nu_a)(1 + nu_a)/Y_a + 2(2 - nu_b)(1 + nu_b)/Y_b)``.

    Notes
    -----
    Floating-point order of ``createGeff`` in ``src/global_properties.cpp``.
    """
    b = 2.0 * (2.0 - nu) * (1.0 + nu) / y
    return 1.0 / (b[:, None] + b[None, :])


def beta(e: np.ndarray, *, fix_id: str | None = None) -> np.ndarray:
    """Damping factor beta per type pair (dimensionless, <= 0).

    Parameters
    ----------
    e : numpy.ndarray
        Shape (n, n): coefficientRestitution per type pair (dimensionless).
    fix_id : str, optional
        Id of the fix that defines ``e``, for the error.

    Returns
    -------
    numpy.ndarray
        Shape (n, n): ``beta = ln e / sqrt(ln^2 e + pi^2)``.

    Raises
    ------
    PropertyError
        For a coefficientRestitution <= 0, which has no logarithm: LIGGGHTS stops on it
        before (``0.05 < coefficientRestitution <= 1 required``). Values in (0, 0.05],
        which LIGGGHTS refuses as well, still give their beta.

    Notes
    -----
    ``createBetaEff`` in ``src/global_properties.cpp``. The logarithm is the C
    library's (``math.log``), as in LIGGGHTS; NumPy's SIMD ``log`` may differ by an ulp.
    """
    if not (e > 0).all():
        a, b = (int(k) + 1 for k in np.argwhere(~(e > 0))[0])
        raise PropertyError(
            f"0.05 < coefficientRestitution <= 1 required: types {a}-{b} have "
            f"{e[a - 1, b - 1]!r}, which has no damping factor beta (ln e); use values "
            "in (0.05, 1]", name="coefficientRestitution", fix_id=fix_id)
    log_e = np.array([math.log(v) for v in e.ravel()]).reshape(e.shape)
    return log_e / np.sqrt(log_e**2 + math.pi**2)


def rolling_stiffness_name(tables: Mapping[str, Property]) -> str | None:
    """Name the epsd3 stiffness prefactor is read from.

    Parameters
    ----------
    tables : mapping of str to Property
        The tables by name.

    Returns
    -------
    str or None
        ``"rollingStiffness"`` (what LIGGGHTS 3.8.0 needs) when that scalar exists, else
        ``"coeffRollingStiffness"`` when a scalar of that (documented but unread) name
        exists, else None.
    """
    for name in (LIGGGHTS_ROLLING_STIFFNESS, DOCUMENTED_ROLLING_STIFFNESS):
        prop = tables.get(name)
        if prop is not None and prop.layout == "scalar":
            return name
    return None
