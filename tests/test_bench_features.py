"""``benchmarks/bench_features.py``: every variant is a valid script that differs as named.

Nothing is timed here. Each variant's edit of the bed script must apply (the benchmark
refuses an edit that matches nothing) and must change what it says it changes, as the
script reader sees it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from epsd3.lexer import parse_script

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))
bench_features = pytest.importorskip("bench_features")


def _commands(text: str) -> list[tuple[str, ...]]:
    return [(c.name, *c.args) for c in parse_script(text)]


@pytest.mark.parametrize(("name", "edit"), bench_features.VARIANTS[1:],
                         ids=[v[0] for v in bench_features.VARIANTS[1:]])
def test_variant_edits_apply(name: str, edit) -> None:
    base = (BENCH / "bed" / "in.bench_bed").read_text()
    new = edit(base)
    assert new != base
    cmds = _commands(new)
    lines = [" ".join(c) for c in cmds]
    walls = [w for w in lines if " wall/gran " in w]
    pair = next(w for w in lines if w.startswith("pair_style"))
    if name == "no rolling model":
        assert "rolling_friction" not in pair and all("rolling_friction" not in w for w in walls)
    elif name == "no walls":
        assert walls == []
    elif name == "hooke instead of hertz":
        assert "model hooke" in pair and any("characteristicVelocity" in w for w in lines)
    elif name == "torsionTorque on":
        assert pair.endswith("torsionTorque on") and all(w.endswith("torsionTorque on")
                                                         for w in walls)
    else:  # rmu or eta_r zero everywhere
        key = ("coefficientRollingFriction" if "rmu" in name
               else "coefficientRollingViscousDamping")
        assert next(w for w in lines if key in w).endswith("2 0 0 0 0")
