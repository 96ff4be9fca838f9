"""Which ``fix property/global`` tables each LIGGGHTS contact sub-model reads.

The sub-models declare it themselves (:attr:`~epsd3.laws.base.SubModel.requires` of the rows
of :mod:`epsd3.laws.registry`, plus the registry's ``CHECK_ONLY`` table for LIGGGHTS
sub-models epsd3 checks but cannot run): :func:`model_spec` reads it from there, so a law
registered from outside the package is checked like the built-in ones.
:meth:`~epsd3.material.properties.PropertyRegistry.issues` checks a registry against it.

Notes
-----
The declarations follow ``src/normal_model_hertz.h``, ``src/normal_model_hooke.h``,
``src/tangential_model_history.h``, ``src/tangential_model_no_history.h`` and
``src/rolling_model_{epsd3,epsd,epsd2,cdt}.h`` of LIGGGHTS-PUBLIC (identical in 3.8.0 for
these features).

The epsd3 stiffness prefactor is the scalar ``rollingStiffness`` in LIGGGHTS 3.8.0
(:data:`~epsd3.laws.rolling.LIGGGHTS_ROLLING_STIFFNESS`), although its documentation names it
``coeffRollingStiffness`` (which the code uses only as the peratomtypepair kR2kcMax of
``rolling_friction luding``).
"""

from __future__ import annotations

from typing import NamedTuple

from epsd3.laws.base import Requirement
from epsd3.laws.registry import LIGGGHTS_SLOTS, known, requirements

__all__ = ["DOCUMENTED_ROLLING_STIFFNESS", "MODEL_PROPERTIES", "ModelSpec", "known_models",
           "model_spec"]

#: The name the LIGGGHTS epsd3 documentation gives that prefactor (LIGGGHTS does not read it).
DOCUMENTED_ROLLING_STIFFNESS = "coeffRollingStiffness"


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


def model_spec(keyword: str) -> ModelSpec | None:
    """What the sub-model ``keyword`` reads, from the registry now; None for an unknown one."""
    found = requirements(keyword)
    return None if found is None else ModelSpec(LIGGGHTS_SLOTS[found[0]], found[1])


def known_models() -> tuple[str, ...]:
    """The keywords :func:`model_spec` knows, in LIGGGHTS' slot order."""
    return known()


#: The built-in sub-models' specs, keyword -> ModelSpec (a snapshot at import; hooke asks for
#: coefficientRestitution under the caller name "model hooke viscous" even without ``viscous
#: on``; no_history reports itself as "tangential_model history").
MODEL_PROPERTIES: dict[str, ModelSpec] = {k: model_spec(k) for k in known_models()}
