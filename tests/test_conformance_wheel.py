"""The conformance suite from a built wheel, in a fresh virtual environment (issue 15).

The wheel is built from a copy of the sources (``pip wheel --no-deps --no-build-isolation``,
or with build isolation when the running environment lacks ``wheel``), installed with its
dependencies from the package index (or pip's cache) into a new ``python -m venv``, and the
suite runs from a folder outside the repository holding only the example's modules, with the
plugin found through its ``pytest11`` entry point (no ``-p``, no ``PYTHONPATH``): epsd3's own
kernel, with the stepper test on ``epsd3 run`` of a shipped deck, and the plain-Python
``calcRollTorque`` pass; each deliberately wrong variant fails exactly the tests that name its
error. Skipped with the reason when the wheel cannot be built or its dependencies cannot be
installed (offline without a cache).

In the default suite, so that CI runs it (issue 15: "CI runs this from a built wheel"): the
``test`` extra brings ``wheel``, so the build needs no isolated environment. Measured on
the 2-core machine: the wheel 2.6 MB; the build, the venv and the installation from
pip's cache about 28 s, the five runs of the suite 20 s.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from test_conformance import (
    EXAMPLES,
    FAST,
    IMPLEMENTATIONS,
    assert_cap_report,
    conformance_command,
    failed_tests,
)

ROOT = Path(__file__).resolve().parents[1]
#: The largest wheel the issue allows ("a few MB at most"); measured 2.6 MB.
MAX_WHEEL_BYTES = 5_000_000
#: The shipped deck the stepper test runs with epsd3 run, and its steps (a prefix of the run).
STEPPER_CASE, STEPPER_STEPS = "roll_plane_base", "200"


def _clean_env() -> dict[str, str]:
    """The environment without this checkout on the path and without the running venv."""
    return {k: v for k, v in os.environ.items()
            if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}


def _pip(python: Path | str, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(python), "-m", "pip", "--disable-pip-version-check", *args],
                          cwd=cwd, env=_clean_env(), capture_output=True, text=True,
                          timeout=900)


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(the venv's python, a user's folder with the example modules) with the wheel installed."""
    tmp = tmp_path_factory.mktemp("wheel")
    source = tmp / "source"  # a copy: the build writes build/ and *.egg-info next to it
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, source / name)
    shutil.copytree(ROOT / "src", source / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    dist = tmp / "dist"
    built = _pip(sys.executable, "wheel", "--no-deps", "--no-build-isolation", str(source),
                 "-w", str(dist), cwd=tmp)
    if built.returncode != 0:  # e.g. no `wheel` here: let pip fetch the build requirements
        built = _pip(sys.executable, "wheel", "--no-deps", str(source), "-w", str(dist), cwd=tmp)
    if built.returncode != 0:
        pytest.skip(f"cannot build the wheel (offline?): {built.stderr.strip()[-400:]}")
    (wheel,) = dist.glob("epsd3-*.whl")
    size = wheel.stat().st_size
    print(f"wheel {wheel.name}: {size / 1e6:.2f} MB")
    assert size <= MAX_WHEEL_BYTES, f"the wheel is {size / 1e6:.2f} MB"
    venv.create(tmp / "venv", with_pip=True)
    python = tmp / "venv" / "bin" / "python"
    done = _pip(python, "install", str(wheel), cwd=tmp)
    if done.returncode != 0:
        pytest.skip("cannot install the wheel's dependencies (offline without a pip cache?): "
                    + done.stderr.strip()[-400:])
    user = tmp / "user"  # outside the repository: only the user's own modules
    user.mkdir()
    for path in [*EXAMPLES.glob("*.py"), EXAMPLES / "pytest.ini"]:
        shutil.copy2(path, user / path.name)
    where = subprocess.run([str(python), "-c", "import epsd3; print(epsd3.__file__)"],
                           cwd=user, env=_clean_env(), capture_output=True, text=True,
                           check=True).stdout
    assert str(tmp / "venv") in where and str(ROOT) not in where, where
    return python, user


def test_the_wheel_runs_the_suite_and_names_each_wrong_implementation(
        installed: tuple[Path, Path]) -> None:
    python, user = installed
    runs = {}
    for impl, (extra, _) in IMPLEMENTATIONS.items():
        args = conformance_command(impl, extra)
        if impl == "epsd3:epsd3":  # the stepper test too: epsd3 run of a shipped deck
            args += ["--epsd3-stepper", f"{python.parent / 'epsd3'} run {{script}}",
                     "--epsd3-steps", STEPPER_STEPS, "-k", f"not stepper or {STEPPER_CASE}"]
        else:
            args += ["-k", "not stepper"]
        runs[impl] = subprocess.Popen([str(python), "-m", "pytest", *args], cwd=user,
                                      env=_clean_env(), stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True)
    for impl, proc in runs.items():
        out, _ = proc.communicate(timeout=900)
        expected = IMPLEMENTATIONS[impl][1]
        assert failed_tests(out) == expected, f"{impl}:\n{out[-3000:]}"
        assert proc.returncode == (1 if expected else 0), f"{impl}:\n{out[-3000:]}"
        passed = 11 - len(expected) + (impl == "epsd3:epsd3")  # + the stepper's case
        assert f"{passed} passed" in out, f"{impl}:\n{out[-3000:]}"
        if impl == FAST:
            assert_cap_report(out)
    # no example database where it runs (hypothesis keeps only its own constants cache there)
    assert not (user / ".hypothesis" / "examples").exists()
