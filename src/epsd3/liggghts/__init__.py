"""Layer 4, LIGGGHTS scripts: the input front end, the grammar, variables and formulas,
dumps and the script runner that drives the stepper below it, and the real LIGGGHTS run
from Python (:func:`run`, :mod:`epsd3.liggghts.executable`).
"""

from __future__ import annotations

import importlib
from typing import Any

#: Names of this package loaded on first use (PEP 562), so that importing a submodule
#: does not import the executable runner.
_LAZY = {"run": "epsd3.liggghts.executable"}


def __getattr__(name: str) -> Any:
    home = _LAZY.get(name)
    if home is None:
        raise AttributeError(f"module 'epsd3.liggghts' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value
