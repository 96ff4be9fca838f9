"""Test other codes (and epsd3) against LIGGGHTS 3.8.0: assert helpers and reference cases.

The layer above :mod:`epsd3.analysis` (``docs/architecture.md``), for pytest suites outside
this project (see ``docs/testing.md``).

Reference cases
---------------
reference, cases, ReferenceCase
    The LIGGGHTS runs shipped with the package: deck, scene as epsd3 builds it, outputs
    (:mod:`epsd3.testing.reference`).
Table
    Named float64 columns of an output (:mod:`epsd3.testing.columns`).

The names are loaded on first use (PEP 562), as in :mod:`epsd3`.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Public name -> the module that defines it.
_HOME = {
    "ReferenceCase": "epsd3.testing.reference",
    "Table": "epsd3.testing.columns",
    "cases": "epsd3.testing.reference",
    "reference": "epsd3.testing.reference",
}

__all__ = sorted(_HOME)


def __getattr__(name: str) -> Any:
    """Import the module that defines ``name`` on first use (PEP 562)."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'epsd3.testing' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value
