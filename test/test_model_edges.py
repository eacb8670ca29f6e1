"""Stability edges: whatever the input, the model answers finitely or raises naming the input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from octogripper_ros.model import beam, force, rod, section_fe, tables, wrap, wrap_estimates
from octogripper_ros.model.cli import bend_at_level, main
from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design, chamber_volume_mm3
from octogripper_ros.model.limits import pressure_limit
from octogripper_ros.model.section_fe import solve_section

NAMES = {"alpha_deg", "K", "pressure_kpa", "object_radius_mm"}

# Every way of asking the model for an answer at one pressure (the shared input check).
ASK = {
    "level 1": lambda d, p: beam.bend(d, p),
    "level 2": lambda d, p: section_fe.bend(d, p),
    "level 3": lambda d, p: tables.bend(d, p),
    "level 4": lambda d, p: rod.bend(d, p),
    "gas volume": lambda d, p: tables.chamber_gas_volume_mm3(d, p),
    "tip force": lambda d, p: force.tip_force(d, p, 30.0),
    "wrap": lambda d, p: wrap.wrap_contact(d, p, 100.0),
}
EDGES = [
    (-1.0, ">= 0 kPa"),
    (-50.0, ">= 0 kPa"),
    (float("nan"), "finite"),
    (float("inf"), "finite"),
    (300.0, "Gent locking"),
    (5000.0, "Gent locking"),
]


@pytest.mark.parametrize("who", sorted(ASK))
@pytest.mark.parametrize(("p", "reason"), EDGES)
def test_every_level_fails_the_same_way_at_each_pressure_edge(
    who: str, p: float, reason: str
) -> None:
    with pytest.raises(ModelError) as err:
        ASK[who](Design(9.0), p)
    assert err.value.parameter == "pressure_kpa" and reason in err.value.reason
    assert not isinstance(err.value, ConvergenceError)  # refused before any solve


def test_levels_2_and_3_share_one_mesh_converged_limit() -> None:
    lim = pressure_limit(Design(9.0))
    # the curvature peak at K = 2 on the tables' mesh (h = 0.05: 281.5 kPa; h = 0.035: 282.9)
    assert 278.0 < lim.kpa < 286.0 and "locking" in lim.reason
    assert tables.max_pressure_kpa(Design(9.0)) == lim.kpa
    tables.bend(Design(9.0), lim.kpa)  # answers up to the limit ...
    with pytest.raises(ModelError):
        tables.bend(Design(9.0), lim.kpa + 0.5)  # ... and not past it
    # a coarse level-2 mesh locks before the converged limit: it says its mesh is too coarse
    with pytest.raises(ConvergenceError) as err:
        section_fe.bend(Design(9.0), 276.0, h=0.2)
    assert err.value.parameter == "mesh_h" and "too coarse" in str(err.value)


def test_cli_level2_runs_at_the_tables_mesh_or_the_one_given(capsys) -> None:
    assert main(["curvature", "--alpha", "9", "--pressure", "-1", "--level", "2"]) == 2
    assert ">= 0 kPa" in capsys.readouterr().err
    argv = ["curvature", "--alpha", "9", "--pressure", "100", "--level", "2", "--json"]
    assert main([*argv, "--mesh-h", "0.3"]) == 0
    coarse = capsys.readouterr().out
    assert bend_at_level(Design(9.0), 100.0, 2, 0.3).kappa_avg == pytest.approx(
        float(coarse.split('"kappa_avg": ')[1].split(",")[0])
    )


def test_an_arm_that_would_curl_through_itself_is_refused() -> None:
    d = Design(0.0)  # a 4.2 mm pencil: uniform curvature, a full turn by ~190 kPa
    lim = pressure_limit(d)
    assert 150.0 < lim.kpa < 200.0 and "curls into itself" in lim.reason
    for level in (1, 3, 4):
        with pytest.raises(ModelError) as err:
            bend_at_level(d, 200.0, level)
        assert err.value.parameter == "pressure_kpa" and "itself" in err.value.reason
    b = tables.bend(d, lim.kpa)  # just below it: nearly a full turn, but clear of itself
    assert np.degrees(np.sum(b.segment_kappa_per_mm) * b.lambda_inner * 5.0) > 300.0
    # the 4.5 deg arm's 250 kPa spiral (the paper) is no self-contact: its tip curls inside
    assert tables.bend(Design(4.5), 250.0).kappa_max > 0


def test_a_rod_that_cannot_converge_says_why() -> None:
    class Stuck(rod.Rod):  # a contact whose energy rises along its own gradient: no descent
        def contact(self, th):
            n = len(th)
            return float(np.sum(th)) * 1e9, -np.ones(n) * 1e9, np.eye(n)

    r = Stuck(Design(9.0), 20)
    r.law(100.0)
    with pytest.raises(ConvergenceError) as err:
        r.solve(r.rest_angles())
    msg = err.value.reason
    assert "Newton stalled" in msg and "residual" in msg and "free rod" in msg
    assert err.value.parameter == "pressure_kpa" and err.value.value == 100.0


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
        p = wrap_estimates.wrap_table_pressure_kpa(d, r)
    except ModelError as exc:
        assert exc.parameter in ("object_radius_mm", "alpha_deg")
        return
    assert 0.0 <= p <= tables.max_pressure_kpa(d)


@pytest.mark.parametrize("alpha", [0.0, 1e-6, 30.0])
def test_extreme_but_valid_taper_angles_work(alpha: float) -> None:
    b = tables.bend(Design(alpha), 150.0)
    assert b.kappa_avg > 0 and math.isfinite(b.tip_xy_mm[0])
    assert beam.bend(Design(alpha), 150.0).kappa_avg < b.kappa_avg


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
