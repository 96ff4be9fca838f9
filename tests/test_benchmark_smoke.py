"""The benchmark's plain NumPy version and C loop compute what the library kernel computes.

Nothing is timed here: ``benchmarks/bench_kernel.py`` times them, after the same check.
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_kernel.py"


@pytest.fixture(scope="module")
def bench() -> Iterator[ModuleType]:
    spec = importlib.util.spec_from_file_location("bench_kernel", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop(spec.name, None)


def _edge_inputs(bench: ModuleType):
    """300 random contacts whose first blocks of 20 are edge cases."""
    inputs = bench.make_inputs(300, seed=5)
    w, en, hist, fn, rmu = inputs.w, inputs.en, inputs.m_hist, inputs.fn, inputs.rmu
    w[:, 0:40] = 0.0  # zero rotation ...
    hist[:, 0:20] = 0.0  # ... with and without history (M = 0: 0/0 when also Fn = 0)
    w[:, 40:60] = en[:, 40:60] * np.linspace(-5.0, 5.0, 20)  # rotation parallel to the normal
    fn[60:80] = 0.0
    fn[10:15] = 0.0
    rmu[80:100] = 0.0
    hist[:, 80:90] = 0.0
    return inputs


def test_baseline_and_c_loop_agree_with_library(bench: ModuleType, tmp_path: Path) -> None:
    inputs = _edge_inputs(bench)
    want = bench.reference(inputs)
    # the edge blocks reach both branches and stay finite
    assert want.capped[60:80].all() and not want.capped[0:20].any()
    assert np.isfinite(want.torque).all()

    bench.check_agrees("plain NumPy", bench.prepare_baseline(inputs)(), want, inputs)
    try:
        c_loop = bench.build_c_loop(tmp_path)
    except bench.CLoopUnavailableError as exc:
        pytest.skip(f"plain NumPy checked; C loop not built: {exc}")
    bench.check_agrees("C loop", c_loop.prepare(inputs)(), want, inputs)
