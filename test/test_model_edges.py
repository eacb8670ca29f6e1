"""Stability edges: whatever the input, the model answers finitely or raises naming the input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from octogripper_ros.model import beam, tables
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, chamber_volume_mm3
from octogripper_ros.model.section_fe import solve_section

NAMES = {"alpha_deg", "K", "pressure_kpa", "object_radius_mm"}


@settings(max_examples=150, deadline=None)
@given(
    alpha=st.floats(-5.0, 40.0),
    K=st.floats(0.5, 4.0),
    p=st.floats(-50.0, 400.0),
    tapered=st.booleans(),
)
def test_tables_never_return_nan(alpha: float, K: float, p: float, tapered: bool) -> None:
    try:
        b = tables.bend(Design(alpha_deg=alpha, K=K, tapered=tapered), p)
    except ModelError as exc:
        assert exc.parameter in NAMES
        return
    for v in (b.kappa_min, b.kappa_avg, b.kappa_max, *b.tip_xy_mm, b.cavity_volume_ratio):
        assert math.isfinite(v)
    assert np.all(np.isfinite(b.kappa_per_mm)) and np.all(np.isfinite(b.inner_line_xy_mm))
    assert -1e-12 <= b.kappa_min <= b.kappa_avg + 1e-12 <= b.kappa_max + 2e-12


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(0.0, 30.0), r=st.floats(-10.0, 2000.0))
def test_wrap_pressure_is_in_range_or_raises(alpha: float, r: float) -> None:
    d = Design(alpha)
    try:
        p = tables.wrap_pressure_kpa(d, r)
    except ModelError as exc:
        assert exc.parameter == "object_radius_mm"
        return
    assert 0.0 <= p <= tables.max_pressure_kpa(d)


@pytest.mark.parametrize("alpha", [0.0, 1e-6, 30.0])
def test_extreme_but_valid_taper_angles_work(alpha: float) -> None:
    b = tables.bend(Design(alpha), 200.0)
    assert b.kappa_avg > 0 and math.isfinite(b.tip_xy_mm[0])
    assert beam.bend(Design(alpha), 200.0).kappa_avg < b.kappa_avg


def test_coarsest_allowed_mesh_still_answers_and_coarser_raises() -> None:
    r = solve_section([150.0], h=0.35)
    assert 0.03 < r.g[0] < 0.08
    with pytest.raises(ModelError) as err:
        solve_section([150.0], h=0.5)
    assert err.value.parameter == "mesh_h"


def test_k_just_above_its_geometric_limit_solves() -> None:
    r = solve_section([100.0, 200.0], K=1.65, h=0.3)  # chamber nearly touches the axis
    assert np.all(np.isfinite(r.g)) and r.g[1] > r.g[0] > 0


def test_gas_volume_follows_the_ballooning_chamber() -> None:
    d = Design(9.0)
    v0 = chamber_volume_mm3(d)
    assert tables.chamber_gas_volume_mm3(d, 0.0) == pytest.approx(v0, rel=1e-6)
    v = [tables.chamber_gas_volume_mm3(d, p) for p in (50.0, 150.0, 250.0)]
    assert v0 < v[0] < v[1] < v[2]
