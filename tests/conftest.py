"""Shared test configuration.

Hypothesis runs derandomized (a fixed seed per test) whenever ``CI`` is set or
``HYPOTHESIS_PROFILE=ci`` is given, so that CI is deterministic; locally the
``dev`` profile explores new examples on every run.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", derandomize=True, max_examples=150, deadline=None,
    suppress_health_check=[HealthCheck.too_slow], print_blob=True,
)
settings.register_profile("dev", max_examples=100, deadline=None)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev")
settings.load_profile(PROFILE)


def _without_local_constants() -> None:
    """Derandomized draws that do not depend on which modules a worker has imported.

    Hypothesis (6.131 and later) mixes into its draws the literals of the "local" modules in
    ``sys.modules`` (outside site-packages and test folders: the editable ``src/epsd3``,
    ``validation/``, ``benchmarks/``). Which of those a pytest-xdist worker has imported
    depends on the tests it ran before, so a derandomized test drew different examples in
    the whole suite than alone. With no local constants a test draws the same examples
    whatever ran before it, and a checkout draws what an installed copy draws.
    """
    try:
        from hypothesis.internal.conjecture import providers
        from hypothesis.internal.constants_ast import Constants
    except ImportError:  # an older hypothesis: no local constants
        return
    if hasattr(providers, "_get_local_constants"):
        empty = Constants()
        providers._get_local_constants = lambda: empty


if PROFILE == "ci":
    _without_local_constants()
