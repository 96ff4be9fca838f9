"""The documentation: the site builds without a warning, links resolve, messages are real.

* ``mkdocs build --strict`` of ``mkdocs.yml`` (the pages of ``docs/`` and the API reference
  generated from the docstrings) into a temporary folder: any warning fails the build (broken
  links and anchors, pages missing from the nav, unresolved cross-references, docstrings griffe
  cannot parse).
* Every relative link of ``docs/*.md``, ``examples/README.md`` and ``README.md`` points to a file
  that exists.
* Every message that ``docs/properties.md`` quotes for a property check is what
  :mod:`epsd3.material.properties` actually says for that case.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from epsd3 import PropertyRegistry
from epsd3.errors import Epsd3Error

ROOT = Path(__file__).parents[1]
PAGES = sorted((ROOT / "docs").glob("*.md")) + sorted((ROOT / "docs" / "api").glob("*.md"))
LINKED = [*PAGES, ROOT / "README.md", ROOT / "examples" / "README.md"]
#: ``[text](target)`` links outside code; images included.
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
CODE = re.compile(r"`[^`\n]*`")


def _links(path: Path) -> list[str]:
    text = CODE.sub("", FENCE.sub("", path.read_text(encoding="utf-8")))
    return [t for t in LINK.findall(text)
            if "://" not in t and not t.startswith(("mailto:", "#"))]


def test_docs_build_strict(tmp_path: Path) -> None:
    pytest.importorskip("mkdocs", reason='the docs build needs pip install ".[docs]"')
    pytest.importorskip("mkdocstrings", reason='the docs build needs pip install ".[docs]"')
    pytest.importorskip("material", reason='the docs build needs pip install ".[docs]"')
    # NO_MKDOCS_2_WARNING: mkdocs-material prints a banner about its successor; it is not a
    # warning about this site.
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file",
         str(ROOT / "mkdocs.yml"), "--site-dir", str(tmp_path / "site")],
        cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)
    log = done.stdout + done.stderr
    assert done.returncode == 0, log
    assert "WARNING" not in log, log
    site = tmp_path / "site"
    for page in ("index.html", "model/index.html", "api/laws.rolling/index.html"):
        assert (site / page).is_file(), f"{page} was not built"
    api = (site / "api" / "laws.rolling" / "index.html").read_text(encoding="utf-8")
    # the generated reference holds the kernel's parameters and its Notes equations
    assert "update_history" in api and 'class="arithmatex"' in api
    assert ":func:" not in api and ".. math::" not in api  # the Sphinx markup was converted


@pytest.mark.parametrize("page", LINKED, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_exist(page: Path) -> None:
    broken = []
    for target in _links(page):
        path = target.split("#", 1)[0]
        if path and not (page.parent / path).exists():
            broken.append(target)
    assert not broken, f"{page.relative_to(ROOT)} links to missing files: {broken}"


def test_api_pages_cover_the_namespace_and_the_modules() -> None:
    """Every name of ``epsd3.__all__`` is in the namespace table, every module has a page."""
    import epsd3

    index = (ROOT / "docs" / "api" / "index.md").read_text(encoding="utf-8")
    missing = [n for n in epsd3.__all__ if n != "__version__" and f"[`{n}`]" not in index
               and f"[`epsd3.{n}`]" not in index]
    assert not missing, f"docs/api/index.md does not list {missing}"
    pages = {line[4:].strip() for page in (ROOT / "docs" / "api").glob("*.md")
             for line in page.read_text(encoding="utf-8").splitlines()
             if line.startswith("::: ")}
    for name in epsd3.__all__:
        module = getattr(getattr(epsd3, name), "__module__", None)
        if module is not None:
            assert module in pages, f"epsd3.{name} lives in {module}, which has no API page"


def test_link_pattern_finds_links() -> None:
    """The link test would notice a broken link (guards the pattern itself)."""
    found = _links(ROOT / "docs" / "index.md")
    assert "model.md" in found and "../examples/README.md" in found


# ---------------------------------------------------------------------- property messages
def _registry(**override: tuple[str, object] | None) -> PropertyRegistry:
    """A complete two-type registry for hertz/hooke + history + epsd3, with overrides."""
    reg = PropertyRegistry(2)
    tables: dict[str, tuple[str, object] | None] = {
        "youngsModulus": ("peratomtype", [1e7, 2e7]),
        "poissonsRatio": ("peratomtype", [0.3, 0.25]),
        "coefficientRestitution": ("peratomtypepair", [[0.6, 0.7], [0.7, 0.8]]),
        "coefficientFriction": ("peratomtypepair", [[0.5, 0.4], [0.4, 0.3]]),
        "coefficientRollingFriction": ("peratomtypepair", [[0.1, 0.2], [0.2, 0.1]]),
        "coefficientRollingViscousDamping": ("peratomtypepair", [[0.3, 0.3], [0.3, 0.3]]),
        "rollingStiffness": ("scalar", 2.25),
        "characteristicVelocity": ("scalar", 0.5),
    }
    tables.update(override)
    for k, (name, entry) in enumerate(tables.items()):
        if entry is not None:
            style, values = entry
            n_cols = None
            if isinstance(values, tuple):
                values, n_cols = values
            reg.set(name, style, values, n_cols=n_cols, fix_id=f"m{k + 1}")
    return reg


def _set(name: str, style: str, values: object, **kw: object) -> Callable[[], object]:
    return lambda: PropertyRegistry(2).set(name, style, values, **kw)


def _run(models: list[str], **override: tuple[str, object] | None) -> Callable[[], object]:
    return lambda: _registry(**override).require(models)


def _duplicate() -> None:
    reg = PropertyRegistry(2)
    reg.set("youngsModulus", "peratomtype", [1e7, 1e7], fix_id="m1")
    reg.set("youngsModulus", "peratomtype", [1e7, 1e7], fix_id="m1b")


MATRIX = "coefficientFriction"
#: (case, what triggers it, the text docs/properties.md quotes for it)
MESSAGES: list[tuple[str, Callable[[], object], str]] = [
    ("unknown style", _set("x", "tensor", 1, fix_id="m1"),
     "Unknown style. Valid styles are scalar, vector, atomtype/peratomtype, matrix, or "
     "atomtypepair/peratomtypepair"),
    ("not a multiple of nCols", _set(MATRIX, "peratomtypepair", [1, 2, 3], n_cols=2),
     "the number of default values must be a multiple of nCols."),
    ("not square", _set(MATRIX, "peratomtypepair", [0.5, 0.4], n_cols=2),
     "per-atomtype property matrix must be symmetric, i.e. N atom types require you to "
     "define N columns and N rows with N*N total values"),
    ("asymmetric", _set(MATRIX, "peratomtypepair", [[0.5, 0.4], [0.3, 0.3]]),
     "per-atomtype property matrix must be symmetric"),
    ("duplicate", _duplicate,
     "There is already a fix that registers a variable of the same name"),
    ("no values", _set("x", "vector", []),
     "Illegal fix property/global command, not enough arguments"),
    ("name", _set("two words", "scalar", 1), "the property name must be one word"),
    ("not numbers", _set("x", "vector", ["a"]), "must be numbers (in a regular table)"),
    ("flat matrix", _set("x", "peratomtypepair", [1, 2, 3, 4]),
     "a flat matrix list needs n_cols"),
    ("n_cols float", _set("x", "peratomtypepair", [1, 2, 3, 4], n_cols=2.0),
     "n_cols must be an integer"),
    ("n_cols negative", _set("x", "peratomtypepair", [1, 2, 3, 4], n_cols=-2),
     "nCols must be >= 1"),
    ("not finite", _set("x", "vector", [np.nan]), "must be finite"),
    ("n_cols for a vector", _set("x", "vector", [1, 2], n_cols=2),
     "nCols is only used by matrix styles"),
    ("nested vector", _set("x", "vector", [[1, 2]]), "values must be a flat list"),
    ("3-D matrix", _set("x", "matrix", np.zeros((2, 2, 2))), "a matrix needs a 2-D table"),
    ("n_cols mismatch", _set("x", "matrix", [[1, 2], [3, 4]], n_cols=3),
     "but the table has"),
    ("scalar with several values", _set("rollingStiffness", "scalar", [2.0, 3.0]),
     "LIGGGHTS uses the first"),
    ("missing", _run(["hertz", "history", "epsd3"], coefficientRollingViscousDamping=None),
     "Could not locate a fix/property storing value(s) for "),
    ("wrong style", _run(["epsd3"], rollingStiffness=("peratomtype", [2.25, 2.25])),
     "scalar style required for fix property/global variable rollingStiffness for usage "
     "with rolling_model epsd3"),
    ("peratomtype length", _run(["hertz"], youngsModulus=("peratomtype", [1e7])),
     "Fix property/global: Length not correct for variable youngsModulus, length should be "
     "equal to 2 (= number of atom types)"),
    ("peratomtypepair length", _run(["history"], coefficientFriction=("peratomtypepair",
                                                                      [[0.5]])),
     "Fix property/global: Length not correct for variable coefficientFriction, length should "
     "be equal to 4 ( = number of atom types * number of atom types)"),
    ("short vector", _run(["hertz"], youngsModulus=("vector", [1e7])),
     "Length not sufficient for variable youngsModulus for usage with model hertz"),
    ("small matrix", _run(["history"], coefficientFriction=("matrix", ([0.5, 0.4], 1))),
     "Trying to access matrix, but column index out of bounds"),
    ("asymmetric matrix", _run(["history"], coefficientFriction=("matrix", [[0.5, 0.4],
                                                                           [0.3, 0.3]])),
     "which LIGGGHTS does not check for symmetry"),
    ("soft", _run(["hertz"], youngsModulus=("peratomtype", [1e6, 2e7])),
     "youngsModulus >= 5e6 required for SI units (use command 'soft_particles yes' to "
     "override)"),
    ("hard", _run(["hertz"], youngsModulus=("peratomtype", [2e9, 2e7])),
     "youngsModulus <= 1e9 required for SI units (use command 'hard_particles yes' to "
     "override)"),
    ("poisson", _run(["hertz"], poissonsRatio=("peratomtype", [0.6, 0.2])),
     "0 <= poissonsRatio <= 0.5 required"),
    ("restitution", _run(["hertz"], coefficientRestitution=("peratomtypepair",
                                                            [[0.05, 0.7], [0.7, 0.8]])),
     "0.05 < coefficientRestitution <= 1 required"),
    ("rollingStiffness", _run(["epsd3"], rollingStiffness=("scalar", 0.5)),
     "rollingStiffness >= 1 required for SI units"),
    ("characteristicVelocity", _run(["hooke"], characteristicVelocity=("scalar", 1e-3)),
     "characteristicVelocity >= 1e-2 required for SI units"),
    ("documented name", _run(["epsd3"], rollingStiffness=None,
                             coeffRollingStiffness=("scalar", 2.25)),
     "Could not locate a fix/property storing value(s) for rollingStiffness as requested by "
     "rolling_model epsd3."),
    ("both names", _run(["epsd3"], coeffRollingStiffness=("scalar", 3.0)),
     "differ: LIGGGHTS 3.8.0 epsd3 uses rollingStiffness and ignores coeffRollingStiffness."),
    ("ntypes", lambda: PropertyRegistry(0),
     "`ntypes` must be an integer >= 1 (create_box N)"),
    ("units", lambda: PropertyRegistry(1, units="imperial"),
     "`units` must be one of lj, real, metal, si, cgs, electron, micro, nano"),
    ("gather type", lambda: _registry().gather(MATRIX, np.array([1, 3]), np.array([1, 1])),
     "`itype` has atom type 3 at index 1; atom types run from 1 to ntypes = 2 (create_box 2)"),
    ("gather dtype", lambda: _registry().gather(MATRIX, np.array([1.0]), np.array([1])),
     "`itype` must be a 1-D array of integer atom types"),
    ("gather shapes", lambda: _registry().gather(MATRIX, np.array([1]), np.array([1, 1])),
     "`itype` and `jtype` must have the same shape"),
    ("unknown model", lambda: _registry().require(["luding"]),
     "`models` has 'luding'; known: hertz, hooke, history, no_history, epsd3, epsd, epsd2, cdt"),
]


def _message(trigger: Callable[[], object]) -> str:
    """The error message, or the warnings, that ``trigger`` produces."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            trigger()
        except Epsd3Error as exc:
            return str(exc)
    assert caught, "the case produced neither an error nor a warning"
    return " ".join(str(w.message) for w in caught)


@pytest.mark.parametrize(("case", "trigger", "quoted"), MESSAGES, ids=[m[0] for m in MESSAGES])
def test_property_messages_are_quoted_as_epsd3_says_them(
    case: str, trigger: Callable[[], object], quoted: str
) -> None:
    page = (ROOT / "docs" / "properties.md").read_text(encoding="utf-8")
    assert quoted in _message(trigger), f"{case}: epsd3 does not say {quoted!r}"
    shown = quoted.replace("`", "")
    assert shown in page.replace("`", ""), f"{case}: docs/properties.md does not quote {quoted!r}"
