"""Which contact laws a scene uses, the tables they read, and their call order.

:class:`ContactModel` mirrors ``pair_style gran model N tangential T rolling_friction R``
with its keywords; :class:`MaterialTables` holds the per-type-pair constants it needs,
built once from a :class:`~epsd3.material.properties.PropertyRegistry`; :func:`contact_forces`
evaluates a batch of contacts in LIGGGHTS' order: surface (geometry, in
:mod:`epsd3.dem.contacts`) -> normal -> tangential -> rolling (spec 1). A sub-model that is
``None`` costs nothing: no history column, no table, no kernel call.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.contacts import ContactGeometry
from epsd3.errors import InputError
from epsd3.laws.common import float_dtype
from epsd3.laws.normal import NormalResult, hertz, hooke
from epsd3.laws.rolling import epsd3
from epsd3.laws.tangential import history
from epsd3.material.properties import PropertyRegistry

__all__ = ["ContactForces", "ContactModel", "MaterialTables", "contact_forces"]

NORMAL_MODELS = ("hertz", "hooke")
TANGENTIAL_MODELS = ("history",)
ROLLING_MODELS = ("epsd3",)


@dataclass(frozen=True)
class ContactModel:
    """The contact law of a scene, by LIGGGHTS keyword.

    Parameters
    ----------
    normal : {"hertz", "hooke"}
        ``model``.
    tangential : {"history", None}
        ``tangential``; None is no tangential force at all.
    rolling : {"epsd3", None}
        ``rolling_friction``; None is no rolling resistance.
    torsion_torque : bool
        ``torsionTorque on`` of epsd3.
    tangential_damping : bool
        ``tangential_damping`` (default on).
    limit_force : bool
        ``limitForce on``: tensile normal forces are set to 0.
    """

    normal: str = "hertz"
    tangential: str | None = "history"
    rolling: str | None = "epsd3"
    torsion_torque: bool = False
    tangential_damping: bool = True
    limit_force: bool = False

    def __post_init__(self) -> None:
        for name, value, allowed in (("normal", self.normal, NORMAL_MODELS),
                                     ("tangential", self.tangential, (*TANGENTIAL_MODELS, None)),
                                     ("rolling", self.rolling, (*ROLLING_MODELS, None))):
            if value not in allowed:
                raise InputError(f"`{name}` must be one of {allowed}, got {value!r}")
        if self.torsion_torque and self.rolling is None:
            raise InputError("`torsion_torque` needs a rolling model (LIGGGHTS: torsionTorque "
                             "is a keyword of rolling_friction epsd3)")

    @property
    def keywords(self) -> tuple[str, ...]:
        """The LIGGGHTS model keywords in use, as the registry's requirements know them."""
        return tuple(k for k in (self.normal, self.tangential, self.rolling) if k is not None)

    @property
    def history_width(self) -> int:
        """Doubles of history per contact: 3 for tangential history, 3 for epsd3."""
        return 3 * (self.tangential is not None) + 3 * (self.rolling is not None)

    @property
    def rolling_slice(self) -> slice:
        """Rows of the rolling history in a history array."""
        start = 3 if self.tangential is not None else 0
        return slice(start, start + 3)


@dataclass(frozen=True)
class MaterialTables:
    """Per-type-pair constants, indexed directly by 1-based types (row/column 0 unused)."""

    y_eff: NDArray[np.float64]
    g_eff: NDArray[np.float64] | None
    beta: NDArray[np.float64] | None
    log_e: NDArray[np.float64] | None
    mu: NDArray[np.float64] | None
    rmu: NDArray[np.float64] | None
    eta_r: NDArray[np.float64] | None
    k_fac: float
    characteristic_velocity: float

    @property
    def dtype(self) -> np.dtype:
        """Precision of the contact arithmetic: float64 (LIGGGHTS) or float32 (:meth:`astype`)."""
        return self.y_eff.dtype

    def astype(self, dtype: np.dtype | type) -> MaterialTables:
        """These tables in ``dtype``: contacts are then evaluated in that precision.

        float32 is not LIGGGHTS (which computes in double): positions, velocities,
        the contact geometry and the sums over contacts stay float64, the normal,
        tangential and rolling laws run in float32 (``docs/performance.md``).
        """
        dtype = float_dtype(dtype)
        return replace(self, **{f.name: getattr(self, f.name).astype(dtype)
                                for f in fields(self)
                                if isinstance(getattr(self, f.name), np.ndarray)})

    @property
    def rolling_pairs(self) -> str:
        """Which type pairs have rolling resistance: ``"all"``, ``"some"`` or ``"none"``.

        A pair with ``rmu = 0`` has ``k_r = 0`` and ``M_max = 0``: its epsd3 torque and
        history are exactly zero, so its contacts skip the kernel.
        """
        if self.rmu is None:
            return "none"
        live = self.rmu[1:, 1:] != 0.0
        return "all" if live.all() else "some" if live.any() else "none"

    @property
    def damped(self) -> bool:
        """True when some type pair has a rolling dashpot (``eta_r != 0``)."""
        return self.eta_r is not None and bool(np.any(self.eta_r[1:, 1:] != 0.0))

    @classmethod
    def from_registry(cls, reg: PropertyRegistry, model: ContactModel) -> MaterialTables:
        """Check ``reg`` for ``model`` as LIGGGHTS does at a run, then build the tables.

        Raises
        ------
        PropertyError, MissingPropertyError
            As :meth:`PropertyRegistry.require`, with the line to add.
        """
        reg.require(model.keywords)

        def pad(table: np.ndarray) -> np.ndarray:
            out = np.zeros((table.shape[0] + 1, table.shape[1] + 1))
            out[1:, 1:] = table
            return out

        e = reg.pair_table("coefficientRestitution")
        log_e = np.array([math.log(v) for v in e.ravel()]).reshape(e.shape)
        hertzian = model.normal == "hertz"
        return cls(
            y_eff=pad(reg.youngs_effective()),
            g_eff=pad(reg.shear_effective()) if hertzian else None,
            beta=pad(reg.beta()) if hertzian else None,
            log_e=None if hertzian else pad(log_e),
            mu=pad(reg.pair_table("coefficientFriction")) if model.tangential else None,
            rmu=pad(reg.pair_table("coefficientRollingFriction")) if model.rolling else None,
            eta_r=(pad(reg.pair_table("coefficientRollingViscousDamping"))
                   if model.rolling else None),
            k_fac=reg.rolling_stiffness() if model.rolling else 0.0,
            characteristic_velocity=(reg.scalar("characteristicVelocity")
                                     if model.normal == "hooke" else 0.0),
        )


class ContactForces(NamedTuple):
    """What a batch of contacts applies, each per contact.

    Attributes
    ----------
    force_i : ndarray, shape (3, m)
        Force on particle i in N (on j: minus this).
    torque_i, torque_j : ndarray, shape (3, m)
        Torques on i and j in N m (``torque_j`` unused for walls).
    fn : ndarray, shape (m,)
        Signed normal force in N.
    ft : ndarray, shape (3, m) or None
        Tangential force on i in N.
    rolling : ndarray, shape (3, m) or None
        epsd3 torque M in N m (``-M`` on i, ``+M`` on j).
    capped : ndarray of bool, shape (m,) or None
        Full rolling mobilisation.
    sliding : ndarray of bool, shape (m,) or None
        Coulomb sliding.
    """

    force_i: NDArray[np.float64]
    torque_i: NDArray[np.float64]
    torque_j: NDArray[np.float64]
    fn: NDArray[np.float64]
    ft: NDArray[np.float64] | None
    rolling: NDArray[np.float64] | None
    capped: NDArray[np.bool_] | None
    sliding: NDArray[np.bool_] | None


def contact_forces(
    model: ContactModel,
    tables: MaterialTables,
    geo: ContactGeometry,
    itype: np.ndarray,
    hist: np.ndarray,
    *,
    dt: float,
    update_history: bool,
) -> ContactForces:
    """Forces and torques of a batch of contacts; updates ``hist`` (h, m) in place.

    The order is LIGGGHTS': normal, then tangential (force and its torque
    ``-cr (e_n x F_t)``), then rolling (``-M`` on i, ``+M`` on j). The laws run in
    the precision of the tables (:attr:`MaterialTables.dtype`); ``hist`` keeps its own.
    """
    dtype = tables.dtype
    if geo.en.dtype != dtype:  # float32 contact arithmetic
        geo = geo.astype(dtype)
    pair = itype * tables.y_eff.shape[1] + geo.jtype  # flat index into the (n+1, n+1) tables

    def per_pair(table: np.ndarray) -> np.ndarray:
        return table.ravel().take(pair)  # about 3x faster than table[itype, jtype]

    if model.normal == "hertz":
        normal = hertz(geo.overlap, geo.vn, geo.r_eff, geo.m_eff, per_pair(tables.y_eff),
                       per_pair(tables.g_eff), per_pair(tables.beta),
                       tangential_damping=model.tangential_damping,
                       limit_force=model.limit_force, dtype=dtype, check_finite=False)
    else:
        normal = hooke(geo.overlap, geo.vn, geo.r_eff, geo.m_eff, per_pair(tables.y_eff),
                       per_pair(tables.log_e),
                       characteristic_velocity=tables.characteristic_velocity,
                       tangential_damping=model.tangential_damping,
                       limit_force=model.limit_force, dtype=dtype, check_finite=False)
    en = geo.en
    force = normal.fn * en
    torque_i = torque_j = None
    ft = sliding = rolling = capped = None
    if model.tangential is not None:
        shear = hist[0:3]
        tang = history(shear, geo.vtr, en, normal.kt, normal.gammat, normal.fn,
                       per_pair(tables.mu), dt=dt, update_history=update_history,
                       check_finite=False, dtype=dtype)
        hist[0:3] = tang.shear
        ft, sliding = tang.ft, tang.sliding
        force += ft
        tor = np.empty_like(ft)
        tor[0] = en[1] * ft[2] - en[2] * ft[1]
        tor[1] = en[2] * ft[0] - en[0] * ft[2]
        tor[2] = en[0] * ft[1] - en[1] * ft[0]
        torque_i = -geo.cri * tor
        torque_j = -geo.crj * tor
    if torque_i is None:  # no tangential model: the torques start from zero
        torque_i, torque_j = np.zeros_like(force), np.zeros_like(force)
    if model.rolling is not None:
        rows = model.rolling_slice
        rolling, capped = _rolling(model, tables, geo, per_pair, normal, hist[rows], dt=dt,
                                   update_history=update_history)
        torque_i -= rolling
        torque_j += rolling
    return ContactForces(force, torque_i, torque_j, normal.fn, ft, rolling, capped, sliding)


def _rolling(model: ContactModel, tables: MaterialTables, geo: ContactGeometry,
             per_pair: Callable[[np.ndarray], np.ndarray], normal: NormalResult,
             hist: np.ndarray, *, dt: float, update_history: bool
             ) -> tuple[np.ndarray, np.ndarray]:
    """The epsd3 torque and capped flags; updates the rolling history ``hist`` in place.

    Only contacts of type pairs with ``rmu != 0`` reach the kernel (the others have
    a zero torque and history), and without any ``eta_r != 0`` the kernel runs
    without its dashpot.
    """
    m = geo.i.size
    which = tables.rolling_pairs
    idx = None
    rmu = per_pair(tables.rmu)
    if which == "some":
        live = rmu != 0.0
        idx = np.flatnonzero(live)
        if idx.size == m:
            idx = None
        elif idx.size == 0:
            which = "none"
    dtype = tables.dtype
    if which == "none":
        if update_history:
            hist[...] = 0.0  # what the kernel leaves with rmu = 0
        return np.zeros((3, m), dtype), np.zeros(m, dtype=bool)
    eta_r = per_pair(tables.eta_r) if tables.damped else None
    kn, fn, r_eff, i_r, w, en = normal.kn, normal.fn, geo.r_eff, geo.i_r, geo.w, geo.en
    if idx is not None:
        kn, fn, r_eff, i_r, rmu = (a.take(idx) for a in (kn, fn, r_eff, i_r, rmu))
        eta_r = None if eta_r is None else eta_r.take(idx)
        w, en, sub = (np.take(a, idx, axis=1) for a in (w, en, hist))
    else:
        sub = hist
    sub = sub.astype(dtype, copy=False)  # a float32 copy of a float64 history
    res = epsd3(w, en, sub, kn, fn, r_eff, i_r, rmu, eta_r, k_fac=tables.k_fac, dt=dt,
                torsion_torque=model.torsion_torque, update_history=update_history,
                out=(np.empty_like(w), sub, np.empty(w.shape[1], dtype=bool)),
                check_finite=False, dtype=dtype)
    if idx is None:
        if sub is not hist:
            hist[...] = sub
        return res.torque, res.capped
    hist[:, idx] = sub
    if update_history:
        hist[:, np.flatnonzero(~live)] = 0.0
    torque, capped = np.zeros((3, m), dtype), np.zeros(m, dtype=bool)
    torque[:, idx] = res.torque
    capped[idx] = res.capped
    return torque, capped
