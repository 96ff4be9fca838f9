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
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))
