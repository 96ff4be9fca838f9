"""docs/commands.md lists every command and style ``epsd3 run`` runs or refuses, row for row.

Each table of the page names the registry it mirrors; a registry entry without a row (a
command added to the code only) or a row naming nothing (a command removed) fails here,
with the line to add.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from epsd3.dem.mesh_motion import MOVERS
from epsd3.liggghts import script
from epsd3.liggghts.commands import COMMANDS
from epsd3.liggghts.commands.computes import COMPUTE_STYLES
from epsd3.liggghts.commands.dumps import DUMP_STYLES
from epsd3.liggghts.commands.fixes import FIX_STYLES, WALL_PRIMITIVES
from epsd3.liggghts.frontend import CONTROL_COMMANDS

PAGE = Path(__file__).resolve().parents[1] / "docs" / "commands.md"

#: Table marker (the words after ``<!-- table:``) -> the names its registry holds.
REGISTRIES = {
    "commands": set(COMMANDS) | set(CONTROL_COMMANDS),
    "fix styles": set(FIX_STYLES),
    "wall primitives": set(WALL_PRIMITIVES),
    "compute styles": set(COMPUTE_STYLES),
    "dump styles": set(DUMP_STYLES),
    "movement styles": set(MOVERS),
    "refused": set(script._UNSUPPORTED),
}


def tables(text: str) -> dict[str, set[str]]:
    """The names in the first column of each marked table (every `name` there)."""
    out: dict[str, set[str]] = {}
    lines = text.splitlines()
    for k, line in enumerate(lines):
        m = re.match(r"<!-- table: ([a-z ]+?) \(", line)
        if m is None:
            continue
        names: set[str] = set()
        for row in lines[k + 3:]:  # after the header and the |---| line
            if not row.startswith("|"):
                break
            names |= set(re.findall(r"`([^`]+)`", row.split("|")[1]))
        out[m.group(1)] = names
    return out


def test_every_table_is_there() -> None:
    assert set(tables(PAGE.read_text())) == set(REGISTRIES)


@pytest.mark.parametrize("table", sorted(REGISTRIES))
def test_each_registry_has_exactly_its_rows(table: str) -> None:
    rows = tables(PAGE.read_text())[table]
    missing = sorted(REGISTRIES[table] - rows)
    extra = sorted(rows - REGISTRIES[table])
    assert not missing, (f"docs/commands.md, table {table!r}: add a row for each of "
                         f"{missing}: | `name` | options | notes |")
    assert not extra, f"docs/commands.md, table {table!r}: no such entry in the code: {extra}"


def test_a_missing_row_is_found() -> None:
    """The check can fail: the page without its `print` fix row misses it."""
    text = PAGE.read_text()
    row = next(r for r in text.splitlines() if r.startswith("| `print` | `N STRING"))
    assert "print" not in tables(text.replace(row + "\n", ""))["fix styles"]
