"""The conformance suite (``pytest --pyargs epsd3.conformance``) run from this checkout.

The suite runs in a child pytest from ``examples/conformance/`` (its ``pytest.ini`` keeps
this repository's configuration out) with the plugin loaded by ``-p`` (``-p no:epsd3`` keeps
an installed entry point of another copy out): epsd3's own kernel and the plain-Python
``calcRollTorque`` of the example pass, each deliberately wrong variant fails exactly the
tests that name its error (and the comparison on whole batches), a bad option is a usage
error naming it (the five implementations from the checkout are slow tests).
``tests/test_conformance_wheel.py`` runs the same from a built wheel in a fresh virtual
environment, in the default suite.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from epsd3.conformance.adapter import PerContact, Vectorised, load_object
from epsd3.errors import InputError
from epsd3.testing.strategies import RollingBatch

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "conformance"
PER_CONTACT = ["--epsd3-adapter", "epsd3.conformance.adapter:PerContact"]
WHOLE = "test_torque_and_history_match_epsd3"
#: Implementation -> (its extra options, the tests it fails). The example's variants are
#: wrong in one way each; the failing tests are the property's and the whole comparison.
IMPLEMENTATIONS = {
    "epsd3:epsd3": ([], set()),
    "calc_roll_torque:calc_roll_torque": (PER_CONTACT, set()),
    "wrong_dashpot_at_cap:calc_roll_torque": (
        PER_CONTACT, {WHOLE, "test_dashpot_switched_off_at_the_cap"}),
    "wrong_torsion_kept:calc_roll_torque": (
        PER_CONTACT, {WHOLE, "test_torsion_removed_without_torsion_torque"}),
    "wrong_cap_radius:calc_roll_torque": (
        PER_CONTACT, {WHOLE, "test_cap_at_full_mobilisation",
                      "test_symmetry_under_exchange_of_i_and_j"}),
}
#: Examples per property test: enough for every wrong variant to show its error on the
#: derandomized batches, few enough for seconds per run.
EXAMPLES_PER_TEST = "5"
VECTORS = ("w", "en", "m_hist", "omega_i", "omega_j")
_FAILED = re.compile(r"^FAILED \S*::(\w+)", re.M)


def failed_tests(output: str) -> set[str]:
    """The names of the tests a ``pytest -q -rf`` run reports as failed."""
    return set(_FAILED.findall(output))


def conformance_command(impl: str, extra: list[str]) -> list[str]:
    """The arguments after ``python -m pytest`` that run the suite on ``impl``."""
    return ["-q", "-rf", "-p", "no:cacheprovider", "--pyargs", "epsd3.conformance",
            "--epsd3-impl", impl, *extra, "--epsd3-examples", EXAMPLES_PER_TEST]


def run_here(args: list[str]) -> subprocess.CompletedProcess[str]:
    """``python -m pytest`` with this checkout's epsd3 and plugin, in examples/conformance."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"),
                                                         os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:epsd3", "-p",
                           "epsd3.conformance.plugin", *args], cwd=EXAMPLES, env=env,
                          capture_output=True, text=True, timeout=300)


#: The wrong variant whose report is checked word for word (``assert_cap_report``).
FAST = "wrong_cap_radius:calc_roll_torque"


def assert_cap_report(out: str) -> None:
    """The cap's message names the property, the contact and R_i/R*, R_j/R*."""
    assert "the cap at full mobilisation: |M| = |Fn| R* rmu" in out
    assert re.search(r"R_i / R\* = [\d.]+, R_j / R\* = [\d.]+", out)
    assert "radius_i = " in out and "|M| at the cap: got" in out


# From the checkout: slow, since the default suite runs the same five implementations from a
# built wheel (tests/test_conformance_wheel.py, which also checks the cap's report).
@pytest.mark.slow
@pytest.mark.parametrize("impl", list(IMPLEMENTATIONS))
def test_the_suite_fails_exactly_the_tests_of_each_error(impl: str) -> None:
    extra, expected = IMPLEMENTATIONS[impl]
    done = run_here([*conformance_command(impl, extra), "-k", "not stepper"])
    assert failed_tests(done.stdout) == expected, done.stdout[-3000:]
    assert done.returncode == (1 if expected else 0), done.stdout[-3000:]
    assert f"{11 - len(expected)} passed" in done.stdout, done.stdout[-3000:]
    if impl == FAST:
        assert_cap_report(done.stdout)


def test_without_an_implementation_everything_is_skipped_with_the_reason() -> None:
    done = run_here(["-q", "-rs", "-p", "no:cacheprovider", "--pyargs", "epsd3.conformance"])
    assert done.returncode == 0, done.stdout[-2000:]
    assert "passed" not in done.stdout and "failed" not in done.stdout
    assert "no rolling law to test: pass --epsd3-impl" in done.stdout
    assert "no stepper to test: pass --epsd3-stepper" in done.stdout


def test_a_bad_option_is_a_usage_error_naming_it() -> None:
    done = run_here(["-p", "no:cacheprovider", "--pyargs", "epsd3.conformance",
                     "--epsd3-impl", "no_such_module:f"])
    assert done.returncode == 4, done.stdout + done.stderr
    assert "--epsd3-impl 'no_such_module:f': cannot import 'no_such_module'" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(("spec", "message"), [
    ("calc_roll_torque", "a colon between the module and the name"),
    ("no_such_module:f", "cannot import 'no_such_module'"),
    ("epsd3.conformance.adapter:nothing", "has no 'nothing'"),
])
def test_load_object_names_the_option_and_the_fix(spec: str, message: str) -> None:
    with pytest.raises(InputError, match=re.escape(message)) as err:
        load_object(spec, "--epsd3-impl")
    assert str(err.value).startswith(f"--epsd3-impl {spec!r}")


def test_per_contact_passes_arguments_by_name_and_honours_only_its_flags() -> None:
    calls = []

    def law(dt, en, m_hist, radius_i, update_history):  # any order, any subset
        calls.append((dt, en, m_hist, radius_i, update_history))
        return m_hist, (0.0, 0.0, 1.0)

    batch = RollingBatch(**{k: (np.arange(6.0).reshape(3, 2) if k in VECTORS else
                                np.array([1.0, 2.0])) for k in RollingBatch.__dataclass_fields__
                            if k not in ("k_fac", "dt")}, k_fac=2.25, dt=1e-5)
    adapter = PerContact(law)
    assert adapter.flags == {"update_history"}
    torque, hist = adapter(batch, torsion_torque=True, update_history=False)
    assert calls == [(1e-5, (0.0, 2.0, 4.0), (0.0, 2.0, 4.0), 1.0, False),
                     (1e-5, (1.0, 3.0, 5.0), (1.0, 3.0, 5.0), 2.0, False)]
    assert np.array_equal(torque, batch.m_hist) and np.array_equal(hist, [[0, 0], [0, 0], [1, 1]])
    with pytest.raises(InputError, match="the parameter\\(s\\) radius, which are not fields"):
        PerContact(lambda w, radius: (w, w))
    with pytest.raises(InputError, match="must return \\(torque, m_hist\\)"):
        PerContact(lambda w: (w,))(batch, torsion_torque=False, update_history=True)
    with pytest.raises(InputError, match="not callable"):
        Vectorised(3.0)
