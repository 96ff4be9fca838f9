"""Every script and notebook in ``examples/`` runs to completion (in a scratch folder).

Scripts run with ``python -W error``. Notebooks run with nbclient in a fresh ``python3`` kernel
of the interpreter that runs the tests (its kernel spec is written to a temporary
``JUPYTER_PATH``, so nothing is registered globally and no other Python can be picked up), with
warnings turned into errors in the kernel, ``MPLBACKEND=Agg`` and a temporary working directory.
Each notebook ends with a cell of ``assert`` statements (its checks against analytic values,
tolerances stated in the notebook), so a notebook whose result is wrong fails here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES_DIR = Path(__file__).parents[1] / "examples"
SCRIPTS = sorted(EXAMPLES_DIR.glob("*.py"))
NOTEBOOKS = sorted(EXAMPLES_DIR.glob("*.ipynb"))
#: Seconds a script may take: a guard against a hang, far above their run times (the longest,
#: compare_rolling_models.py, takes about 80 s alone on one core).
TIMEOUT = 400
#: The first cell run in every notebook: which interpreter, and warnings are errors.
PROLOGUE = "import sys, warnings\nwarnings.simplefilter('error')\nprint(sys.executable)"


def test_there_are_examples() -> None:
    assert SCRIPTS
    assert len(NOTEBOOKS) >= 4


def test_readme_lists_every_example() -> None:
    readme = (EXAMPLES_DIR / "README.md").read_text(encoding="utf-8")
    missing = [p.name for p in SCRIPTS + NOTEBOOKS if f"]({p.name})" not in readme]
    assert not missing, f"examples/README.md does not list {missing}"


#: Scripts whose run is slow: compare_rolling_models.py (about 90 s) calls what
#: tests/test_compare.py tests, on the five variants notebook 05 runs in the default suite.
SLOW_SCRIPTS = {"compare_rolling_models.py"}
#: Notebook 05 (about 75 s) compares the same five rolling models (tests/test_compare.py
#: tests the comparison in the default suite); it runs with ``-m slow``.
SLOW_NOTEBOOKS = {"05_compare_rolling_models.ipynb"}


@pytest.mark.parametrize("script", [
    pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW_SCRIPTS else p for p in SCRIPTS
], ids=lambda p: p.name)
def test_example_runs(script: Path, tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-W", "error", str(script)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=TIMEOUT,
                          env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip()


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_without_outputs(notebook: Path) -> None:
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [], f"cell {k} of {notebook.name} has outputs"
            assert cell["execution_count"] is None, f"cell {k} of {notebook.name} was run"


@pytest.mark.parametrize("notebook", [
    pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW_NOTEBOOKS else p
    for p in NOTEBOOKS
], ids=lambda p: p.name)
def test_notebook_runs(notebook: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    nbformat = pytest.importorskip("nbformat", reason='needs pip install ".[notebook]"')
    nbclient = pytest.importorskip("nbclient", reason='needs pip install ".[notebook]"')
    pytest.importorskip("ipykernel", reason='needs pip install ".[notebook]"')
    kernels = tmp_path / "jupyter" / "kernels" / "python3"
    kernels.mkdir(parents=True)
    spec = {"argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
            "display_name": "Python 3 (epsd3 tests)", "language": "python"}
    (kernels / "kernel.json").write_text(json.dumps(spec), encoding="utf-8")
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("JUPYTER_PLATFORM_DIRS", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("EPSD3_EXAMPLES_DIR", str(EXAMPLES_DIR))
    work = tmp_path / "work"
    work.mkdir()

    nb = nbformat.read(notebook, as_version=4)
    checks = [c for c in nb.cells if c.cell_type == "code" and "assert " in c.source]
    assert checks and checks[-1] is nb.cells[-1], "the last cell must hold the notebook's checks"
    nb.cells.insert(0, nbformat.v4.new_code_cell(PROLOGUE))
    client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=120,
                                     resources={"metadata": {"path": str(work)}})
    client.execute()  # raises CellExecutionError, with the cell and traceback, on any failure

    printed = "".join(o.get("text", "") for o in nb.cells[0].outputs).strip()
    assert Path(printed).resolve() == Path(sys.executable).resolve()
    final = "".join(o.get("text", "") for o in nb.cells[-1].outputs)
    assert "all checks passed" in final
