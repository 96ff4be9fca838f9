"""The pytest plugin of the conformance suite (entry point ``pytest11``: ``epsd3``).

Installed with epsd3, it is inactive unless asked: it adds the options below, and the test
modules of :mod:`epsd3.conformance` are only collected by ``pytest --pyargs
epsd3.conformance``; without ``--epsd3-impl`` (``--epsd3-stepper``) their rolling-law
(stepper) tests are skipped with the reason. Nothing else in a session changes.

Options
-------
``--epsd3-impl package.module:function``
    The rolling law under test. By default its signature is that of :func:`epsd3.epsd3`.
``--epsd3-adapter package.module:Name``
    How to call it (:mod:`epsd3.conformance.adapter`): ``epsd3.conformance.adapter:PerContact``
    for a plain function of one contact, or a class of your own.
``--epsd3-examples N``
    Hypothesis examples per property test (default 50). The examples are derandomized (the
    same command gives the same report) and no example database is written.
``--epsd3-shrink``
    Let hypothesis shrink a failing batch to a minimal one (off by default: a failure is
    reported at once, on the first batch that shows it).
``--epsd3-stepper COMMAND``
    A command template that runs a shipped LIGGGHTS deck with your stepper (see
    :mod:`epsd3.conformance.test_stepper`); ``--epsd3-steps N`` cuts the decks' runs to N
    steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import pytest
from hypothesis import HealthCheck, Phase, settings

from epsd3.conformance.adapter import RollingAdapter, Vectorised, load_object
from epsd3.errors import InputError

__all__ = ["DEFAULT_EXAMPLES", "Session", "conformance_settings", "session"]

#: Hypothesis examples per property test unless ``--epsd3-examples`` says otherwise.
DEFAULT_EXAMPLES = 50


@dataclass(frozen=True)
class Session:
    """What the options of this pytest session asked for.

    Attributes
    ----------
    impl, adapter_spec : str or None
        The ``--epsd3-impl`` and ``--epsd3-adapter`` values.
    adapter : RollingAdapter or None
        The implementation wrapped in its adapter (None without ``--epsd3-impl``).
    examples : int
        Hypothesis examples per property test.
    stepper : str or None
        The ``--epsd3-stepper`` command template.
    shrink : bool
        ``--epsd3-shrink``: let hypothesis shrink a failing batch.
    steps : int or None
        ``--epsd3-steps``: the shipped decks' runs cut to this many steps (None: whole).
    """

    impl: str | None = None
    adapter_spec: str | None = None
    adapter: RollingAdapter | None = None
    examples: int = DEFAULT_EXAMPLES
    stepper: str | None = None
    shrink: bool = False
    steps: int | None = None


_SESSION = [Session()]


def session() -> Session:
    """The options of the running session (defaults outside pytest)."""
    return _SESSION[0]


def conformance_settings() -> settings:
    """The hypothesis settings of the property tests: ``--epsd3-examples`` examples,
    derandomized, no deadline, no example database (nothing written to the working
    folder), and no shrinking of a failing batch unless ``--epsd3-shrink`` (the report then
    shows the first failing batch, with the worst contact named)."""
    phases = tuple(Phase) if session().shrink else tuple(p for p in Phase if p != Phase.shrink)
    return settings(max_examples=session().examples, derandomize=True, deadline=None,
                    database=None, print_blob=False, phases=phases,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def pytest_addoption(parser: pytest.Parser) -> None:
    """The ``--epsd3-*`` options."""
    group = parser.getgroup("epsd3", "epsd3 conformance suite (pytest --pyargs "
                                     "epsd3.conformance)")
    group.addoption("--epsd3-impl", metavar="MODULE:FUNCTION", default=None,
                    help="the rolling law to test against epsd3.epsd3")
    group.addoption("--epsd3-adapter", metavar="MODULE:NAME", default=None,
                    help="wraps --epsd3-impl (default: the signature of epsd3.epsd3; "
                         "epsd3.conformance.adapter:PerContact for a one-contact function)")
    group.addoption("--epsd3-examples", metavar="N", type=int, default=DEFAULT_EXAMPLES,
                    help=f"hypothesis examples per property test (default {DEFAULT_EXAMPLES})")
    group.addoption("--epsd3-shrink", action="store_true", default=False,
                    help="shrink a failing batch to a minimal one (slower failures)")
    group.addoption("--epsd3-stepper", metavar="COMMAND", default=None,
                    help="command template running a shipped deck with your stepper, e.g. "
                         "'mydem -in {script}' (placeholders {script}, {folder})")
    group.addoption("--epsd3-steps", metavar="N", type=int, default=None,
                    help="cut the shipped decks' run to N steps (default: the whole run)")


def pytest_configure(config: pytest.Config) -> None:
    """Load the implementation and its adapter (a usage error names a bad option)."""
    impl, spec = config.getoption("--epsd3-impl"), config.getoption("--epsd3-adapter")
    examples = config.getoption("--epsd3-examples")
    if examples < 1:
        raise pytest.UsageError(f"--epsd3-examples must be at least 1, got {examples}")
    steps = config.getoption("--epsd3-steps")
    if steps is not None and steps < 1:
        raise pytest.UsageError(f"--epsd3-steps must be at least 1, got {steps}")
    if spec is not None and impl is None:
        raise pytest.UsageError("--epsd3-adapter wraps --epsd3-impl: give both")
    adapter = None
    if impl is not None:
        try:
            factory: Callable[[Any], RollingAdapter] = (
                Vectorised if spec is None else load_object(spec, "--epsd3-adapter"))
            adapter = factory(load_object(impl, "--epsd3-impl"))
        except InputError as exc:
            raise pytest.UsageError(str(exc)) from None
    _SESSION[0] = Session(impl, spec, adapter, examples, config.getoption("--epsd3-stepper"),
                          config.getoption("--epsd3-shrink"), steps)


def pytest_unconfigure(config: pytest.Config) -> None:
    """Forget the session's options (an in-process pytest run may follow)."""
    _SESSION[0] = Session()


def pytest_report_header(config: pytest.Config) -> list[str]:
    """One line naming what is tested, when something is."""
    s = session()
    lines = []
    if s.impl is not None:
        lines.append(f"epsd3 conformance: {s.impl} (adapter {s.adapter_spec or 'Vectorised'}) "
                     f"against epsd3.epsd3, {s.examples} examples per property")
    if s.stepper is not None:
        lines.append(f"epsd3 conformance: stepper {s.stepper!r} against the shipped LIGGGHTS "
                     "runs")
    return lines


@pytest.fixture(scope="session")
def epsd3_rolling() -> RollingAdapter:
    """The adapted implementation of ``--epsd3-impl``; skips without it."""
    adapter = session().adapter
    if adapter is None:
        pytest.skip("no rolling law to test: pass --epsd3-impl package.module:function")
    return adapter


@pytest.fixture(scope="session")
def epsd3_stepper() -> str:
    """The ``--epsd3-stepper`` command template; skips without it."""
    command = session().stepper
    if command is None:
        pytest.skip("no stepper to test: pass --epsd3-stepper 'COMMAND {script}'")
    return command
