"""The registry of contact sub-models: one row per (slot, LIGGGHTS keyword).

As LAMMPS' ``gran_sub_mod_register.cpp``: a new law is one class beside its kernel and one
row in :data:`SUB_MODELS` (or one :func:`register` call from outside the package).
:class:`epsd3.dem.model.ContactModel` is composed from these rows, the property checks of
:mod:`epsd3.material` read their :attr:`~epsd3.laws.base.SubModel.requires`, and the time-step
advice their stability modes.

LIGGGHTS has sub-models that epsd3 checks a deck for but cannot run yet (``tangential
no_history``): :data:`CHECK_ONLY` holds the properties LIGGGHTS reads for them, so that
``epsd3 check`` names a missing one as LIGGGHTS does.
"""

from __future__ import annotations

from epsd3.errors import InputError
from epsd3.laws.base import SLOTS, Requirement, SubModel
from epsd3.laws.normal import Hertz, Hooke
from epsd3.laws.rolling import Epsd, Epsd3
from epsd3.laws.rolling_cdt import Cdt
from epsd3.laws.rolling_epsd2 import Epsd2
from epsd3.laws.tangential import History

__all__ = ["CHECK_ONLY", "LIGGGHTS_SLOTS", "SUB_MODELS", "keywords", "known", "register",
           "requirements", "sub_model"]

#: The ``pair_style gran`` keyword of each slot.
LIGGGHTS_SLOTS = {"normal": "model", "tangential": "tangential", "rolling": "rolling_friction"}

#: (slot, LIGGGHTS keyword) -> sub-model class.
SUB_MODELS: dict[tuple[str, str], type[SubModel]] = {
    ("normal", "hertz"): Hertz,
    ("normal", "hooke"): Hooke,
    ("tangential", "history"): History,
    ("rolling", "epsd3"): Epsd3,
    ("rolling", "epsd"): Epsd,
    ("rolling", "epsd2"): Epsd2,
    ("rolling", "cdt"): Cdt,
}


def _needs(caller: str, *props: tuple[str, str]) -> tuple[Requirement, ...]:
    return tuple(Requirement(name, style, caller) for name, style in props)


#: LIGGGHTS keyword -> (slot, what it reads) of the sub-models epsd3 checks but cannot run.
#: ``no_history`` reports itself as ``tangential_model history`` in LIGGGHTS' messages.
CHECK_ONLY: dict[str, tuple[str, tuple[Requirement, ...]]] = {
    "no_history": ("tangential", _needs("tangential_model history",
                                        ("coefficientFriction", "peratomtypepair"))),
}

_INSTANCES: dict[type[SubModel], SubModel] = {}


def register(cls: type[SubModel], *, replace: bool = False) -> type[SubModel]:
    """Add the row ``(cls.slot, cls.keyword) -> cls``; usable as a class decorator.

    Parameters
    ----------
    cls : type
        A subclass of :class:`~epsd3.laws.base.NormalLaw`,
        :class:`~epsd3.laws.base.TangentialLaw` or :class:`~epsd3.laws.base.RollingLaw`.
    replace : bool, default False
        Allow replacing the row of another class under the same key.

    Raises
    ------
    InputError
        For a class that is not a sub-model, an unknown slot, a negative history width, or
        a key already taken by another class (without ``replace``).
    """
    if not (isinstance(cls, type) and issubclass(cls, SubModel)):
        raise InputError(f"`cls` must be a SubModel subclass (NormalLaw, TangentialLaw or "
                         f"RollingLaw of epsd3.laws.base), got {cls!r}")
    slot, keyword = getattr(cls, "slot", None), getattr(cls, "keyword", None)
    if slot not in SLOTS or not (isinstance(keyword, str) and keyword):
        raise InputError(f"{cls.__name__} must set `slot` (one of {SLOTS}) and a non-empty "
                         f"`keyword`, got slot={slot!r}, keyword={keyword!r}")
    if not (isinstance(cls.history_width, int) and cls.history_width >= 0):
        raise InputError(f"{cls.__name__}.history_width must be an int >= 0, got "
                         f"{cls.history_width!r}")
    taken = SUB_MODELS.get((slot, keyword))
    if taken is not None and taken is not cls and not replace:
        raise InputError(f"the {slot} keyword {keyword!r} is taken by {taken.__name__}; pick "
                         f"another keyword, or pass replace=True")
    SUB_MODELS[(slot, keyword)] = cls
    return cls


def keywords(slot: str) -> tuple[str, ...]:
    """The keywords registered for ``slot``, in registration order."""
    return tuple(k for s, k in SUB_MODELS if s == slot)


def known() -> tuple[str, ...]:
    """Every keyword whose properties are known: slot by slot in LIGGGHTS' order, the
    registered ones first, then those of :data:`CHECK_ONLY`."""
    return tuple(k for slot in SLOTS for k in
                 (*keywords(slot), *(k for k, (s, _) in CHECK_ONLY.items() if s == slot)))


def sub_model(slot: str, keyword: str) -> SubModel:
    """The (stateless, shared) instance of the sub-model registered as ``(slot, keyword)``.

    Raises
    ------
    InputError
        For a keyword with no row in :data:`SUB_MODELS`, naming the keywords there are.
    """
    cls = SUB_MODELS.get((slot, keyword))
    if cls is None:
        raise InputError(f"`{slot}` must be one of {keywords(slot)}, got {keyword!r}")
    law = _INSTANCES.get(cls)
    if law is None:
        law = _INSTANCES[cls] = cls()
    return law


def requirements(keyword: str) -> tuple[str, tuple[Requirement, ...]] | None:
    """``(slot, properties)`` LIGGGHTS reads for the sub-model ``keyword``, None if unknown.

    Registered sub-models first, then :data:`CHECK_ONLY`.
    """
    for (slot, key), cls in SUB_MODELS.items():
        if key == keyword:
            return slot, cls.requires
    return CHECK_ONLY.get(keyword)
