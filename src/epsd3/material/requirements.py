"""Which ``fix property/global`` tables each LIGGGHTS contact sub-model reads.

:data:`MODEL_PROPERTIES` maps a sub-model keyword (``hertz``, ``history``, ``epsd3``, ...) to
the properties it looks up at run init, in LIGGGHTS' lookup order, with the caller name its
error messages give. :meth:`~epsd3.material.properties.PropertyRegistry.issues` checks a
registry against it.

Notes
-----
The table follows ``src/normal_model_hertz.h``, ``src/normal_model_hooke.h``,
``src/tangential_model_history.h``, ``src/tangential_model_no_history.h`` and
``src/rolling_model_{epsd3,epsd,epsd2,cdt}.h`` of LIGGGHTS-PUBLIC (identical in 3.8.0 for
these features).

The epsd3 stiffness prefactor is the scalar ``rollingStiffness`` in LIGGGHTS 3.8.0, although
its documentation names it ``coeffRollingStiffness`` (which the code uses only as the
peratomtypepair kR2kcMax of ``rolling_friction luding``).
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = [
    "DOCUMENTED_ROLLING_STIFFNESS",
    "LIGGGHTS_ROLLING_STIFFNESS",
    "MODEL_PROPERTIES",
    "ModelSpec",
    "Requirement",
]

#: The property the epsd3 model of LIGGGHTS 3.8.0 reads its stiffness prefactor from.
LIGGGHTS_ROLLING_STIFFNESS = "rollingStiffness"
#: The name the LIGGGHTS epsd3 documentation gives that prefactor (LIGGGHTS does not read it).
DOCUMENTED_ROLLING_STIFFNESS = "coeffRollingStiffness"


class Requirement(NamedTuple):
    """One property a contact model reads, as LIGGGHTS looks it up.

    Attributes
    ----------
    name : str
        LIGGGHTS property name.
    style : str
        ``"scalar"``, ``"peratomtype"`` or ``"peratomtypepair"``.
    caller : str
        The requester as LIGGGHTS names it in its messages (``"model hertz"``).
    """

    name: str
    style: str
    caller: str


class ModelSpec(NamedTuple):
    """A contact sub-model and the properties it reads, in LIGGGHTS' lookup order.

    Attributes
    ----------
    slot : str
        The ``pair_style gran`` keyword that selects it: ``"model"``, ``"tangential"`` or
        ``"rolling_friction"``.
    requires : tuple of Requirement
    """

    slot: str
    requires: tuple[Requirement, ...]


def _spec(slot: str, caller: str, *props: tuple[str, str]) -> ModelSpec:
    return ModelSpec(slot, tuple(Requirement(n, s, caller) for n, s in props))


_ELASTIC = (("youngsModulus", "peratomtype"), ("poissonsRatio", "peratomtype"))
_RESTITUTION = ("coefficientRestitution", "peratomtypepair")
_FRICTION = ("coefficientFriction", "peratomtypepair")
_ROLL_FRICTION = ("coefficientRollingFriction", "peratomtypepair")
_ROLL_DAMPING = ("coefficientRollingViscousDamping", "peratomtypepair")
_CHAR_VELOCITY = ("characteristicVelocity", "scalar")

#: Properties read by each supported LIGGGHTS contact sub-model, keyed by its keyword.
#: hooke asks for coefficientRestitution under the caller name "model hooke viscous" even
#: without ``viscous on``; no_history reports itself as "tangential_model history".
MODEL_PROPERTIES: dict[str, ModelSpec] = {
    "hertz": _spec("model", "model hertz", *_ELASTIC, _RESTITUTION),
    "hooke": ModelSpec(
        "model",
        (
            *_spec("model", "model hooke", *_ELASTIC, _CHAR_VELOCITY).requires,
            Requirement(*_RESTITUTION, "model hooke viscous"),
        ),
    ),
    "history": _spec("tangential", "tangential_model history", _FRICTION),
    "no_history": _spec("tangential", "tangential_model history", _FRICTION),
    "epsd3": _spec(
        "rolling_friction",
        "rolling_model epsd3",
        _ROLL_FRICTION,
        _ROLL_DAMPING,
        (LIGGGHTS_ROLLING_STIFFNESS, "scalar"),
    ),
    "epsd": _spec("rolling_friction", "rolling_model epsd", _ROLL_FRICTION, _ROLL_DAMPING),
    "epsd2": _spec("rolling_friction", "rolling_model epsd2", _ROLL_FRICTION),
    "cdt": _spec("rolling_friction", "rolling_model cdt", _ROLL_FRICTION),
}
