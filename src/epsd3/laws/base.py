"""What a contact sub-model declares: its slot, keyword, properties, history and modes.

A contact model is composed of one sub-model per slot, evaluated in LIGGGHTS' order
(``src/pair_gran_base.h``: surface, normal, tangential, rolling); an empty slot costs
nothing. Each sub-model is a class that declares, as LAMMPS' granular sub-models do
(``gran_sub_mod.h``: coefficients, history size, checks):

- :attr:`~SubModel.slot` and :attr:`~SubModel.keyword`, the key of its row in
  :mod:`epsd3.laws.registry` (``pair_style gran model hertz`` is ``("normal", "hertz")``);
- :attr:`~SubModel.requires`, the ``fix property/global`` tables it reads, in LIGGGHTS'
  lookup order, under the caller name of LIGGGHTS' messages;
- :attr:`~SubModel.table_names` and :meth:`~SubModel.tables`, the per-type-pair tables it
  builds from them once per scene;
- :attr:`~SubModel.history_width`, the doubles of history it keeps per contact (the
  offsets of a model's sub-models are summed, never written out);
- :attr:`~SubModel.honours`, the model options its kernel honours, and
  :attr:`~SubModel.frame_history`, whether its history is a frame vector (which the
  objective options of :mod:`epsd3.laws.options` carry with the contact frame);
- what the time-step advice of :mod:`epsd3.dem.stability` needs of its stability modes:
  :meth:`NormalLaw.slope` and :meth:`NormalLaw.impact_overlap` for the normal mode, the
  normal result's ``kt``/``gammat`` for the tangential one, :meth:`RollingLaw.stiffness` for
  the rolling and torsion modes;
- what the energy ledger of :mod:`epsd3.dem.energy` needs of it (defaults that fit every law
  of LIGGGHTS 3.8.0): :attr:`NormalLaw.stress_strain_exponent` and
  :meth:`NormalLaw.elastic_force` / :meth:`NormalLaw.elastic_energy`, and the spring part and
  stored energy of a tangential or rolling history (:meth:`TangentialLaw.energy_split`,
  :meth:`TangentialLaw.stored_energy`, :meth:`RollingLaw.energy_split`,
  :meth:`RollingLaw.stored_energy`).

The methods receive the contacts as a :class:`Contacts` (any object with those arrays,
e.g. :class:`epsd3.dem.contacts.ContactGeometry`), the per-contact values of the tables as a
:data:`PerPair` lookup, and the model's switches as :class:`Options`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, ClassVar, NamedTuple, Protocol

import numpy as np
from numpy.typing import DTypeLike, NDArray

if TYPE_CHECKING:  # the laws define their sub-model classes beside their kernels
    from epsd3.laws.normal import NormalResult

__all__ = [
    "SLOTS",
    "Contacts",
    "MaterialSource",
    "NormalLaw",
    "Options",
    "PerPair",
    "Requirement",
    "RollingLaw",
    "SubModel",
    "Tables",
    "TangentialLaw",
    "scalar_table",
]

#: The slots of a contact model in LIGGGHTS' order of evaluation.
SLOTS = ("normal", "tangential", "rolling")

#: ``per_pair(name)``: the values of table ``name`` for each contact of the batch, shape (m,).
PerPair = Callable[[str], NDArray[np.float64]]


class Requirement(NamedTuple):
    """One property a sub-model reads, as LIGGGHTS looks it up.

    Attributes
    ----------
    name : str
        LIGGGHTS property name (``fix ... property/global NAME``).
    style : str
        ``"scalar"``, ``"peratomtype"`` or ``"peratomtypepair"``.
    caller : str
        The requester as LIGGGHTS names it in its messages (``"model hertz"``).
    """

    name: str
    style: str
    caller: str


class MaterialSource(Protocol):
    """What a sub-model may read to build its tables (a
    :class:`~epsd3.material.properties.PropertyRegistry` is one)."""

    def pair_table(self, name: str) -> NDArray[np.float64]:
        """The (n, n) table of a peratomtypepair property, types from 1 at index 0."""

    def scalar(self, name: str) -> float:
        """A scalar property."""

    def youngs_effective(self) -> NDArray[np.float64]:
        """Effective Young's modulus Y* of each type pair, (n, n), Pa."""

    def shear_effective(self) -> NDArray[np.float64]:
        """Effective shear modulus G* of each type pair, (n, n), Pa."""

    def beta(self) -> NDArray[np.float64]:
        """Hertz damping factor of each type pair, (n, n)."""

    def rolling_stiffness(self) -> float:
        """The epsd3 stiffness prefactor (``rollingStiffness``)."""


class Tables(Protocol):
    """The scene's tables as a sub-model sees them (:class:`epsd3.dem.model.MaterialTables`).

    A scalar the replicas of an ensemble do not share is not in ``scalars`` but a per-pair
    table of the same name (:func:`scalar_table`).
    """

    dtype: np.dtype
    scalars: Mapping[str, float]
    #: The names of the tables with a negative entry.
    negative: frozenset[str]


def scalar_table(tables: Tables, name: str, per_pair: PerPair) -> float | NDArray[np.float64]:
    """The scalar table ``name``: its float, or its value per contact (``per_pair(name)``)
    where the replicas of an ensemble (:mod:`epsd3.dem.ensemble`) do not share it."""
    value = tables.scalars.get(name)
    return per_pair(name) if value is None else value


class Options(Protocol):
    """The switches of a contact model a sub-model may read (keywords of ``pair_style gran``).

    Every row of :data:`epsd3.laws.options.OPTIONS` is an attribute (``options.NAME``); the
    three below are LIGGGHTS' own.
    """

    tangential_damping: bool
    limit_force: bool
    torsion_torque: bool


class Contacts(Protocol):
    """A batch of m contacts as the sub-models read it (struct of arrays).

    ``overlap`` (m,) in m, ``vn`` (m,) normal relative velocity in m/s, ``vtr`` (3, m)
    tangential relative velocity in m/s, ``en`` (3, m) unit normal from j to i, ``r_eff``
    (m,) in m, ``m_eff`` (m,) in kg, ``w`` (3, m) relative rotation in rad/s and ``i_r`` (m,)
    rolling inertia in kg m^2; ``is_wall`` is True for a batch of particle-wall contacts.
    """

    overlap: NDArray[np.float64]
    vn: NDArray[np.float64]
    vtr: NDArray[np.float64]
    en: NDArray[np.float64]
    r_eff: NDArray[np.float64]
    m_eff: NDArray[np.float64]
    w: NDArray[np.float64]
    i_r: NDArray[np.float64]
    is_wall: bool


class SubModel(ABC):
    """Base of every sub-model: the declarations, with what an empty declaration means.

    Subclasses set the class attributes; instances carry no state (the tables live in the
    scene's :class:`~epsd3.dem.model.MaterialTables`, the history in the contact lists).
    """

    slot: ClassVar[str]
    keyword: ClassVar[str]
    requires: ClassVar[tuple[Requirement, ...]] = ()
    table_names: ClassVar[tuple[str, ...]] = ()
    history_width: ClassVar[int] = 0
    #: The options of :data:`epsd3.laws.options.OPTIONS` this sub-model's kernel honours
    #: (``ContactModel`` refuses a non-default option that its slot's law does not).
    honours: ClassVar[frozenset[str]] = frozenset()
    #: True when the history rows are one 3-vector in the global frame (a spring), which
    #: the model's objective options carry with the contact frame before the law runs.
    frame_history: ClassVar[bool] = False

    @classmethod
    def tables(cls, source: MaterialSource) -> dict[str, NDArray[np.float64] | float]:
        """The tables this sub-model reads per contact: (n, n) arrays by type pair (types
        from 1 at index 0) or scalars, built once per scene from checked properties; the
        keys are :attr:`table_names`."""
        return {}


class NormalLaw(SubModel):
    """The ``model`` slot: normal force, and the stiffnesses the other slots scale from."""

    slot: ClassVar[str] = "normal"
    #: ``p`` of the elastic force ``kn delta ~ delta^p`` (LIGGGHTS' ``stressStrainExponent``:
    #: 1.5 for Hertz, 1 for Hooke). The secant ``kn``, and with it ``kt`` and ``k_r``, scale
    #: as ``delta^(p - 1)``: the energy ledger books the stored energy their change makes.
    stress_strain_exponent: ClassVar[float] = 1.0

    @abstractmethod
    def force(self, c: Contacts, per_pair: PerPair, tables: Tables, options: Options, *,
              dtype: DTypeLike, check_finite: bool = False) -> NormalResult:
        """Normal force, stiffnesses and dampings of the contacts ``c`` in ``dtype``.

        The law reads ``c.overlap``, ``c.vn``, ``c.r_eff`` and ``c.m_eff`` (the stability
        modes pass contacts at rest). ``check_finite`` is the kernel's: the stepper built
        its inputs and passes False, the time-step advice True.
        """

    def slope(self, result: NormalResult) -> NDArray[np.float64]:
        """``dFn/d(delta)`` of the elastic part in N/m (LIGGGHTS' ``Sn`` for Hertz)."""
        return result.kn

    def elastic_force(self, c: Contacts, result: NormalResult) -> NDArray[np.float64]:
        """Elastic part of the normal force in N, ``kn delta`` (LIGGGHTS'
        ``computeDissipatedEnergy``: the rest of ``Fn`` is the dashpot's)."""
        return result.kn * c.overlap

    def elastic_energy(self, c: Contacts, result: NormalResult) -> NDArray[np.float64]:
        """Elastic energy in J stored at the overlap, ``kn delta^2 / (p + 1)``: Hertz
        ``2/5 kn delta^2`` with the secant kn, Hooke ``1/2 kn delta^2``."""
        return result.kn * c.overlap * c.overlap / (self.stress_strain_exponent + 1.0)

    @abstractmethod
    def impact_overlap(self, m_eff: NDArray[np.float64], r_eff: NDArray[np.float64],
                       per_pair: PerPair, tables: Tables, speed: float
                       ) -> NDArray[np.float64]:
        """Largest overlap in m of a head-on impact at ``speed`` m/s (elastic estimate)."""


class TangentialLaw(SubModel):
    """The ``tangential`` slot: the tangential force of each contact."""

    slot: ClassVar[str] = "tangential"
    #: ``d ln U / d ln kt`` at fixed history: a displacement history stores ``kt |s|^2 / 2``,
    #: which grows with kt (energy ledger).
    energy_stiffness_exponent: ClassVar[float] = 1.0

    @abstractmethod
    def force(self, c: Contacts, normal: NormalResult, per_pair: PerPair, tables: Tables,
              hist: NDArray[np.float64], *, dt: float, update_history: bool,
              dtype: DTypeLike, options: Options | None = None
              ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Tangential force on i (3, m) in N and the sliding flags (m,), in ``dtype``;
        updates ``hist`` (its :attr:`history_width` rows) in place. ``options``: the
        model's switches (None: every option at its default)."""

    def energy_split(self, ft: NDArray[np.float64], hist: NDArray[np.float64],
                     normal: NormalResult) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Spring and dashpot parts (3, m) in N of the force ``ft`` on i, from the history
        ``hist`` after the step: spring ``-kt s``, dashpot ``ft`` minus it. Without a
        history both are 0, and the whole force is slip for the ledger."""
        if self.history_width != 3:
            zero = np.zeros_like(ft)
            return zero, zero
        spring = -normal.kt * hist
        return spring, ft - spring

    def stored_energy(self, hist: NDArray[np.float64], normal: NormalResult
                      ) -> NDArray[np.float64]:
        """Energy in J of the spring (m,), ``kt |s|^2 / 2`` (0 without a history)."""
        if self.history_width != 3:
            return np.zeros(hist.shape[1])
        return 0.5 * normal.kt * (hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2])


class RollingLaw(SubModel):
    """The ``rolling_friction`` slot: the rolling-resistance torque of each contact."""

    slot: ClassVar[str] = "rolling"
    #: ``d ln U / d ln k_r`` at fixed history: a torque history stores ``|M|^2 / (2 k_r)``,
    #: which falls as k_r grows (energy ledger).
    energy_stiffness_exponent: ClassVar[float] = -1.0

    @abstractmethod
    def torque(self, c: Contacts, normal: NormalResult, per_pair: PerPair, tables: Tables,
               options: Options, hist: NDArray[np.float64], *, dt: float,
               update_history: bool) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Torque M (3, m) in N m (``-M`` on i, ``+M`` on j) and the full-mobilisation flags
        (m,), in the tables' precision; updates ``hist`` in place."""

    @abstractmethod
    def stiffness(self, normal: NormalResult, r_eff: NDArray[np.float64],
                  i_r: NDArray[np.float64], per_pair: PerPair, tables: Tables
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Rolling stiffness ``k_r`` in N m/rad and dashpot ``C_r`` in N m s/rad below the
        cap, for the stability modes, from the normal model's result of contacts at rest
        (epsd3 scales ``normal.kn``, epsd2 ``normal.kt``)."""

    def energy_split(self, torque: NDArray[np.float64], hist: NDArray[np.float64]
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Spring and dashpot parts (3, m) in N m of the torque M, from the history after
        the step: spring the stored torque, dashpot M minus it (0 at full mobilisation).
        Without a history both are 0: the whole torque is slip (plastic) for the ledger."""
        if self.history_width != 3:
            zero = np.zeros_like(torque)
            return zero, zero
        return hist, torque - hist

    def stored_energy(self, c: Contacts, normal: NormalResult, per_pair: PerPair,
                      tables: Tables, hist: NDArray[np.float64]) -> NDArray[np.float64]:
        """Energy in J of the spring (m,), ``|M_hist|^2 / (2 k_r)`` with k_r of
        :meth:`stiffness` (0 where k_r is 0, and without a history)."""
        if self.history_width != 3:
            return np.zeros(hist.shape[1])
        kr = self.stiffness(normal, c.r_eff, c.i_r, per_pair, tables)[0]
        msq = hist[0] * hist[0] + hist[1] * hist[1] + hist[2] * hist[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(kr > 0.0, 0.5 * msq / kr, 0.0)
