"""The rolling-model comparison (:mod:`epsd3.analysis.compare`) and its heap measurement."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from epsd3.analysis import compare, measure
from epsd3.analysis.scenes import box_pile
from epsd3.dem.model import ContactModel
from epsd3.errors import InputError
from epsd3.laws.registry import keywords


def _heap_spheres(angle_deg: float, radius: float, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """One sphere per column whose top lies exactly on a plane of slope ``angle_deg``, with
    a plateau column at the wall and spheres below each top (which must not count)."""
    width = 2 * radius
    xc = (np.arange(columns) + 0.5) * width
    top = columns * width * math.tan(math.radians(angle_deg)) - xc * math.tan(
        math.radians(angle_deg))
    z = np.concatenate([top - radius, top - 3 * radius])
    x = np.concatenate([xc, xc])
    return np.stack([x, np.zeros_like(x), z]), np.full(x.size, radius)


@given(st.floats(10.0, 60.0), st.integers(12, 40))
def test_heap_angle_of_an_exact_plane(angle: float, columns: int) -> None:
    x, r = _heap_spheres(angle, 0.0025, columns)
    h = measure.heap(x, r)
    # the tops lie on the line to round-off (~1e-16 relative); polyfit and arctan add a few ulp
    assert h.angle == pytest.approx(angle, rel=1e-9)
    assert h.height == pytest.approx(float((x[2] + r).max()), rel=1e-15)
    assert h.runout == pytest.approx(columns * 0.005, rel=1e-12)
    assert h.columns >= 2


def test_heap_refuses_a_flat_layer_and_bad_shapes() -> None:
    x = np.stack([np.arange(10) * 0.005, np.zeros(10), np.full(10, 0.0025)])
    with pytest.raises(InputError, match="no slope to fit"):
        measure.heap(x, np.full(10, 0.0025))
    with pytest.raises(InputError, match="shape"):
        measure.heap(x[:2], np.full(10, 0.0025))


def test_default_variants_are_the_registered_rolling_models() -> None:
    labels = [v.label for v in compare.default_variants()]
    assert labels == list(keywords("rolling"))
    assert {"epsd3", "epsd"} <= set(labels)


def test_unknown_scene_is_refused_before_any_run() -> None:
    with pytest.raises(InputError, match="scenes"):
        compare.compare(scenes=("rolling", "heap"))


def test_rolling_stop_is_short_of_the_rigid_value_by_the_wind_up() -> None:
    """At dt = 1e-4 s (a third of the critical step) epsd3 stops ~2.3 % short of 0.7 v0^2/(rmu
    g) (docs/validation.md: the dashpot of the wind-up); without the dashpot within 0.3 %."""
    # compare() runs the same rolling_stop: its row is the uncapped run (one run, not two)
    row = compare.compare([compare.Variant("x", ContactModel())], scenes=("rolling",),
                          dt=1e-4)[0]
    ratio, share = row.stop_ratio, row.stop_dashpot_share
    assert math.isnan(row.heap_angle)
    assert 0.96 < ratio < 0.99
    _, capped_ratio, capped_share = compare.rolling_stop(
        ContactModel(capped_rolling_damping=True), dt=1e-4)
    assert capped_share < 1e-3 and abs(capped_ratio - 1.0) < 5e-3
    # the slip works at the constant cap, so the stop is proportional to the energy the slip
    # takes: what the dashpot takes in the wind-up shortens the stop by its share, against
    # the capped run where the dashpot takes (nearly) nothing (measured: 2.6e-3 relative)
    assert share == pytest.approx(1.0 - ratio / capped_ratio, rel=1e-2)


def test_kicked_sphere_rocks_and_settles() -> None:
    rest, rotation = compare.rest_oscillation(ContactModel(), duration=0.1, dt=5e-5)
    # the kick 0.02 rad/s decays (eta_r = 0.3): a tenth of it is left in the last third
    assert 0 < rest < 2e-3
    assert 0 < rotation < 1e-3


def test_open_box_leaves_out_one_wall() -> None:
    closed, opened = box_pile(layers=1), box_pile(layers=1, open_side=True)
    assert len(closed.walls) == 5 and len(opened.walls) == 4
    assert closed.particles.n == 25


def test_markdown_shows_only_the_scenes_run() -> None:
    rows = [compare.Outcome("a", stop_distance=0.17429, stop_ratio=0.977),
            compare.Outcome("b", stop_distance=0.1784, stop_ratio=1.0001)]
    table = compare.markdown(rows)
    assert table.splitlines()[0] == "| model | stop (mm) | stop / 0.7 v0²/(rmu g) |"
    assert "| b | 178.40 | 1.0001 |" in table
    assert "heap" not in table
