"""The contact model of a scene, composed of sub-models from :mod:`epsd3.laws.registry`.

:class:`ContactModel` mirrors ``pair_style gran model N tangential T rolling_friction R``
with its keywords; each keyword picks one row of the sub-model registry, whose class
declares the properties it needs, the tables it reads, its history width and its kernel.
:class:`MaterialTables` holds the per-type-pair tables the sub-models declare, built once
from a :class:`~epsd3.material.properties.PropertyRegistry`; :func:`contact_forces`
evaluates a batch of contacts in LIGGGHTS' order: surface (geometry, in
:mod:`epsd3.dem.contacts`) -> normal -> tangential -> rolling (spec 1). A slot that is
``None`` costs nothing: no history column, no table, no kernel call. The model's options are
the rows of :mod:`epsd3.laws.options`; the objective ones are carried out here, before the
laws run, on the history of each law that declares
:attr:`~epsd3.laws.base.SubModel.frame_history`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from epsd3.dem.contacts import ContactGeometry
from epsd3.errors import InputError
from epsd3.laws.base import NormalLaw, PerPair, RollingLaw, SubModel, TangentialLaw
from epsd3.laws.common import float_dtype
from epsd3.laws.frame import carry_with_frame
from epsd3.laws.options import OPTIONS, Option, validated
from epsd3.laws.registry import LIGGGHTS_SLOTS, SUB_MODELS, sub_model
from epsd3.material.properties import PropertyRegistry

__all__ = ["ContactForces", "ContactModel", "MaterialTables", "contact_forces"]


@dataclass(frozen=True, init=False, repr=False)
class ContactModel:
    """The contact law of a scene, by LIGGGHTS keyword, and its named options.

    Parameters
    ----------
    normal : str, default "hertz"
        ``model``: a ``"normal"`` keyword of :data:`epsd3.laws.registry.SUB_MODELS`
        (``"hertz"``, ``"hooke"``).
    tangential : str or None, default "history"
        ``tangential``; None is no tangential force at all.
    rolling : str or None, default "epsd3"
        ``rolling_friction``; None is no rolling resistance.
    options : mapping or iterable of (str, value), optional
        Options by Python name, as the keywords below (which win); what
        :func:`dataclasses.replace` passes.
    **settings : bool or float
        Any row of :data:`epsd3.laws.options.OPTIONS` by its Python name, each at its default
        when not given (LIGGGHTS' behaviour): LIGGGHTS' ``torsion_torque`` (``torsionTorque
        on``), ``tangential_damping`` (default True) and ``limit_force`` (``limitForce on``),
        and epsd3's own (``docs/model.md``, "Options", lists them all). Each is also an
        attribute (``model.torsion_torque``).

    Attributes
    ----------
    options : tuple of (str, bool or float)
        Every option's value, in the order of :data:`~epsd3.laws.options.OPTIONS`.

    Raises
    ------
    InputError
        For a keyword that has no row in the registry (the message lists those there are),
        an unknown option, a value of the wrong type or out of range, or a non-default
        option whose slot is empty or whose law does not honour it.
    """

    normal: str
    tangential: str | None
    rolling: str | None
    options: tuple[tuple[str, bool | float], ...]

    def __init__(self, normal: str = "hertz", tangential: str | None = "history",
                 rolling: str | None = "epsd3",
                 options: Mapping[str, bool | float] | Iterable[tuple[str, bool | float]] = (),
                 **settings: bool | float) -> None:
        given = {**dict(options), **settings}
        unknown = sorted(set(given) - set(OPTIONS))
        if unknown:
            raise InputError(f"unknown contact-model option(s) {unknown}; the options are "
                             f"{list(OPTIONS)}")
        values = {name: validated(opt, given[name]) if name in given else opt.default
                  for name, opt in OPTIONS.items()}
        for name, value in (("normal", normal), ("tangential", tangential),
                            ("rolling", rolling), ("options", tuple(values.items())),
                            *values.items()):
            object.__setattr__(self, name, value)
        self.laws  # noqa: B018 - look the keywords up now: an unknown one fails here
        for name, value in values.items():
            if value != OPTIONS[name].default:
                self._check_option(OPTIONS[name])

    def _check_option(self, opt: Option) -> None:
        """Refuse a non-default option whose slot is empty or whose law ignores it."""
        law = next((law for law in self.laws if law.slot == opt.slot), None)
        if law is None:
            raise InputError(f"`{opt.name}` needs a {opt.slot} model ({opt.keyword} is a "
                             f"keyword of the {LIGGGHTS_SLOTS[opt.slot]} sub-model)")
        if not (law.frame_history if opt.frame else opt.name in law.honours):
            why = ("its history is not a frame vector" if opt.frame else
                   f"it honours {sorted(law.honours) or 'no option'}")
            raise InputError(f"`{opt.name}` is not an option of {LIGGGHTS_SLOTS[opt.slot]} "
                             f"{law.keyword} ({why})")

    def __repr__(self) -> str:
        changed = "".join(f", {name}={value!r}" for name, value in self.options
                          if value != OPTIONS[name].default)
        return (f"ContactModel(normal={self.normal!r}, tangential={self.tangential!r}, "
                f"rolling={self.rolling!r}{changed})")

    @cached_property
    def laws(self) -> tuple[SubModel, ...]:
        """The sub-models of the filled slots, in LIGGGHTS' order (normal first)."""
        return tuple(sub_model(slot, keyword) for slot, keyword in
                     (("normal", self.normal), ("tangential", self.tangential),
                      ("rolling", self.rolling)) if slot == "normal" or keyword is not None)

    @property
    def normal_law(self) -> NormalLaw:
        """The sub-model of the ``model`` slot."""
        return self.laws[0]

    @cached_property
    def tangential_law(self) -> TangentialLaw | None:
        """The sub-model of the ``tangential`` slot, None when the slot is empty."""
        return next((law for law in self.laws if law.slot == "tangential"), None)

    @cached_property
    def rolling_law(self) -> RollingLaw | None:
        """The sub-model of the ``rolling_friction`` slot, None when the slot is empty."""
        return next((law for law in self.laws if law.slot == "rolling"), None)

    @property
    def keywords(self) -> tuple[str, ...]:
        """The LIGGGHTS model keywords in use, as the registry's requirements know them."""
        return tuple(law.keyword for law in self.laws)

    @property
    def history_width(self) -> int:
        """Doubles of history per contact: the sum of the sub-models' widths, and 3 for the
        previous contact normal when an objective option is on (:attr:`frame_rows`)."""
        laws = sum(law.history_width for law in self.laws)
        return laws + 3 if self.carried else laws

    @cached_property
    def carried(self) -> tuple[tuple[slice, bool], ...]:
        """The frame-vector histories the objective options carry with the contact frame:
        (rows, remove the normal part) per law, in slot order; empty when none is on."""
        on = {opt.slot for name, value in self.options
              if (opt := OPTIONS[name]).frame and value}
        return tuple((self.history_rows(law), law.slot == "rolling" and not self.torsion_torque)
                     for law in self.laws if law.slot in on)

    @property
    def frame_rows(self) -> slice | None:
        """Rows of the previous contact normal (after the laws' rows), None when no
        objective option is on: a model without them stores no normal."""
        if not self.carried:
            return None
        start = sum(law.history_width for law in self.laws)
        return slice(start, start + 3)

    @cached_property
    def _rows(self) -> dict[str, slice]:
        """Slot -> rows of its law's history: the widths of the slots before it, summed."""
        rows, start = {}, 0
        for law in self.laws:
            rows[law.slot] = slice(start, start + law.history_width)
            start += law.history_width
        return rows

    def history_rows(self, law: SubModel) -> slice:
        """Rows of ``law``'s history in a history array (the widths before it, summed)."""
        if law not in self.laws:
            raise InputError(f"{type(law).__name__} is not a sub-model of {self}")
        return self._rows[law.slot]

    @property
    def rolling_slice(self) -> slice:
        """Rows of the rolling history in a history array."""
        return self.history_rows(self.rolling_law)


def _table_names() -> set[str]:
    """Every table name some registered sub-model declares."""
    return {name for cls in SUB_MODELS.values() for name in cls.table_names}


@dataclass(frozen=True)
class MaterialTables:
    """Per-type-pair tables of a scene's sub-models, indexed directly by 1-based types.

    Attributes
    ----------
    ntypes : int
        Number of atom types.
    arrays : mapping of str to ndarray, shape (blocks (ntypes + 1), ntypes + 1)
        The pair tables the sub-models declared (row and column 0 unused), e.g. ``y_eff``,
        ``rmu``; an ensemble's replicas one block of rows each (:meth:`stack`).
    scalars : mapping of str to float
        Their scalars, e.g. ``k_fac``; one the blocks do not share is a table of ``arrays``
        instead (:func:`~epsd3.laws.base.scalar_table`).
    blocks : int, default 1
        The replicas whose tables are stacked (:meth:`stack`).

    A table is also an attribute: ``tables.rmu`` is ``tables.arrays["rmu"]``, and None when
    the scene's sub-models do not read it (e.g. ``rmu`` without a rolling model).
    """

    ntypes: int
    arrays: Mapping[str, NDArray[np.float64]]
    scalars: Mapping[str, float]
    blocks: int = 1

    def __getattr__(self, name: str) -> NDArray[np.float64] | float | None:
        if name.startswith("_") or name in ("ntypes", "arrays", "scalars", "blocks"):
            raise AttributeError(name)  # not (yet) set: copy, pickle and init look these up
        if name in self.arrays:
            return self.arrays[name]
        if name in self.scalars:
            return self.scalars[name]
        if name in _table_names():
            return None
        raise AttributeError(f"{type(self).__name__} has no table {name!r}; the sub-models "
                             f"of this scene read {sorted([*self.arrays, *self.scalars])}")

    def per_pair(self, itype: np.ndarray, jtype: np.ndarray) -> PerPair:
        """The lookup the laws read their tables with, for contacts of types ``itype`` and
        ``jtype``: ``per_pair(name)`` is ``arrays[name][itype, jtype]`` (as one flat ``take``,
        about 3x faster than the fancy index)."""
        pair = itype * (self.ntypes + 1) + jtype
        arrays = self.arrays
        return lambda name: arrays[name].ravel().take(pair)

    @property
    def dtype(self) -> np.dtype:
        """Precision of the contact arithmetic: float64 (LIGGGHTS) or float32 (:meth:`astype`)."""
        return next(iter(self.arrays.values())).dtype

    def astype(self, dtype: np.dtype | type) -> MaterialTables:
        """These tables in ``dtype``: contacts are then evaluated in that precision.

        float32 is not LIGGGHTS (which computes in double): positions, velocities,
        the contact geometry and the sums over contacts stay float64, the normal,
        tangential and rolling laws run in float32 (``docs/performance.md``).
        """
        dtype = float_dtype(dtype)
        return replace(self, arrays={k: a.astype(dtype) for k, a in self.arrays.items()})

    @cached_property
    def rolling_pairs(self) -> str:
        """Which type pairs have rolling resistance: ``"all"``, ``"some"`` or ``"none"``.

        A pair with ``rmu = 0`` has ``k_r = 0`` and ``M_max = 0``: its rolling torque and
        history are exactly zero, so its contacts skip the kernel.
        """
        rmu = self._used("rmu")
        if rmu is None:
            return "none"
        live = rmu != 0.0
        return "all" if live.all() else "some" if live.any() else "none"

    @cached_property
    def negative(self) -> frozenset[str]:
        """The names of the tables with a negative entry (``rmu < 0`` or ``mu < 0`` make the
        kernels guard against ``0 * -inf``; without such an entry they skip the test)."""
        return frozenset(name for name, a in self.arrays.items() if np.any(a < 0.0))

    @cached_property
    def damped(self) -> bool:
        """True when some type pair has a rolling dashpot (``eta_r != 0``)."""
        eta_r = self._used("eta_r")
        return eta_r is not None and bool(np.any(eta_r != 0.0))

    def _used(self, name: str) -> NDArray[np.float64] | None:
        """Table ``name`` without its unused row and column 0 (of every block), or None."""
        table = self.arrays.get(name)
        if table is None:
            return None
        t = self.ntypes + 1
        return table.reshape(self.blocks, t, t)[:, 1:, 1:]

    @classmethod
    def stack(cls, tables: Sequence[MaterialTables]) -> MaterialTables:
        """The tables of an ensemble's replicas, block after block of rows.

        Replica r's contact of types (i, j) reads row ``r (ntypes + 1) + i``, column j
        (:meth:`per_pair` with that row as ``itype``). A scalar all replicas share stays
        one; any other becomes a table of its name, each block filled with its replica's
        value (:func:`~epsd3.laws.base.scalar_table` reads either).

        Raises
        ------
        InputError
            If the tables differ in types, names or precision (different models).
        """
        first = tables[0]
        for k, t in enumerate(tables):
            if (t.ntypes, sorted(t.arrays), sorted(t.scalars), t.dtype, t.blocks) != (
                    first.ntypes, sorted(first.arrays), sorted(first.scalars), first.dtype, 1):
                raise InputError(f"replica {k}'s material tables do not stack with replica "
                                 f"0's (types, tables, precision or blocks differ)")
        arrays = {name: np.concatenate([t.arrays[name] for t in tables])
                  for name in first.arrays}
        scalars = {}
        shape = (first.ntypes + 1, first.ntypes + 1)
        for name, value in first.scalars.items():
            values = [t.scalars[name] for t in tables]
            if all(float.hex(v) == float.hex(value) for v in values):
                scalars[name] = value
            else:
                arrays[name] = np.concatenate([np.full(shape, v, first.dtype) for v in values])
        return cls(first.ntypes, arrays, scalars, len(tables))

    @classmethod
    def from_registry(cls, reg: PropertyRegistry, model: ContactModel) -> MaterialTables:
        """Check ``reg`` for ``model`` as LIGGGHTS does at a run, then build the tables.

        Raises
        ------
        PropertyError, MissingPropertyError
            As :meth:`PropertyRegistry.require`, with the line to add.
        """
        reg.require(model.keywords)
        arrays: dict[str, NDArray[np.float64]] = {}
        scalars: dict[str, float] = {}
        for law in model.laws:
            built = law.tables(reg)
            if sorted(built) != sorted(law.table_names):
                raise InputError(f"{type(law).__name__}.tables() built {sorted(built)}, but its "
                                 f"table_names declare {sorted(law.table_names)}: make them agree")
            for name, value in built.items():
                if isinstance(value, np.ndarray):
                    out = np.zeros((value.shape[0] + 1, value.shape[1] + 1))
                    out[1:, 1:] = value
                    arrays[name] = out
                else:
                    scalars[name] = float(value)
        return cls(reg.ntypes, arrays, scalars)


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
    record: Callable[..., None] | None = None,
) -> ContactForces:
    """Forces and torques of a batch of contacts; updates ``hist`` (h, m) in place.

    The order is LIGGGHTS': normal, then tangential (force and its torque
    ``-cr (e_n x F_t)``), then rolling (``-M`` on i, ``+M`` on j). The laws run in
    the precision of the tables (:attr:`MaterialTables.dtype`); ``hist`` keeps its own.
    ``record``, when given, is called as ``record(geo, normal, per_pair, hist, forces)``
    after the laws (the energy ledger, :mod:`epsd3.dem.energy`).
    """
    if model.carried:  # objective options: turn the stored springs with the contact frame
        hist = _carry_with_frame(model, geo.en, hist, update_history)
    dtype = tables.dtype
    if geo.en.dtype != dtype:  # float32 contact arithmetic
        geo = geo.astype(dtype)
    per_pair = tables.per_pair(itype, geo.jtype)
    normal = model.normal_law.force(geo, per_pair, tables, model, dtype=dtype)
    en = geo.en
    force = normal.fn * en
    ft = sliding = rolling = capped = None
    tangential = model.tangential_law
    if tangential is not None:
        ft, sliding = tangential.force(geo, normal, per_pair, tables,
                                       hist[model.history_rows(tangential)], dt=dt,
                                       update_history=update_history, dtype=dtype,
                                       options=model)
        force += ft
        tor = np.empty_like(ft)
        tor[0] = en[1] * ft[2] - en[2] * ft[1]
        tor[1] = en[2] * ft[0] - en[0] * ft[2]
        tor[2] = en[0] * ft[1] - en[1] * ft[0]
        torque_i = -geo.cri * tor
        torque_j = -geo.crj * tor
    else:  # no tangential model: the torques start from zero
        torque_i, torque_j = np.zeros_like(force), np.zeros_like(force)
    roll = model.rolling_law
    if roll is not None:
        rolling, capped = roll.torque(geo, normal, per_pair, tables, model,
                                      hist[model.history_rows(roll)], dt=dt,
                                      update_history=update_history)
        torque_i -= rolling
        torque_j += rolling
    out = ContactForces(force, torque_i, torque_j, normal.fn, ft, rolling, capped, sliding)
    if record is not None:
        record(geo, normal, per_pair, hist, out)
    return out


def _carry_with_frame(model: ContactModel, en: NDArray[np.float64], hist: np.ndarray,
                      update_history: bool) -> np.ndarray:
    """The histories of ``model.carried`` turned from each contact's previous normal to
    ``en``, their normal part removed where asked (:func:`~epsd3.laws.frame.carry_with_frame`).

    Updating, ``hist`` itself changes and stores ``en`` as the previous normal; otherwise a
    copy is turned (a run setup or a contact dump leaves the history as it is).
    """
    if not update_history:
        hist = hist.copy()
    prev = hist[model.frame_rows]
    en = en.astype(hist.dtype, copy=False)
    for rows, project in model.carried:
        carry_with_frame(hist[rows], prev, en, project=project)
    if update_history:
        prev[...] = en
    return hist
