"""Level 4 on the force rig: the arm pressing on a flat surface, both readings of d, its weight,
its reach."""

import json
import math

import numpy as np
import pytest

from octogripper_ros.model import charts, force
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.limits import pressure_limit

PATH = [50.0, 100.0, 150.0, 200.0]
PEN_TOL_MM = 0.01


@pytest.fixture(scope="module")
def paths() -> dict[tuple[float, float], list[force.ForceResult]]:
    setups = ((3.0, 30.0), (9.0, 30.0), (13.5, 30.0), (13.5, 10.0))
    return {(a, d): force.tip_force(Design(a), PATH, d) for a, d in setups}


def test_the_widest_arm_at_the_nearest_surface_answers_and_never_cuts_it(paths) -> None:
    for (alpha, d), res in paths.items():
        wall = force.surface_y_mm(Design(alpha), "inner_line", d)
        for r in res:
            assert r.wall_y_mm == pytest.approx(wall)
            assert np.max(r.xy_mm[:, 1]) <= wall + PEN_TOL_MM  # the inner line
            assert r.max_penetration_mm <= PEN_TOL_MM  # the tip cap too
            assert r.force_n == pytest.approx(r.tip_force_n + r.body_force_n)
            assert np.isfinite([r.force_n, r.friction_n]).all()


def test_force_rises_with_pressure_and_with_alpha(paths) -> None:
    f = [r.force_n for r in paths[(9.0, 30.0)]]
    assert f[0] == 0.0 and np.all(np.diff(f[1:]) > 0)  # nothing until it reaches the surface
    at200 = [paths[(a, 30.0)][-1].force_n for a in (3.0, 9.0, 13.5)]
    assert np.all(np.diff(at200) > 0)  # the opposite of curvature, as the paper found


def test_which_contact_carries_the_load(paths) -> None:
    thin = paths[(3.0, 30.0)][-1]
    assert thin.carried_by == "tip" and thin.body_contact_mm is None
    wide_near = paths[(13.5, 10.0)][-1]  # the thick arm lays its body on a near surface
    assert wide_near.carried_by == "body" and wide_near.tip_force_n > 0
    lo, hi = wide_near.body_contact_mm
    assert 0 < lo <= hi < 200.0 * 1.2
    assert paths[(3.0, 30.0)][0].carried_by == "none"


@pytest.mark.parametrize("alpha", [3.0, 13.5])
def test_the_two_readings_of_d_place_the_surface_as_they_say(alpha: float) -> None:
    d, design = 20.0, Design(alpha)
    # how far the skin falls from base to tip (the rod's line is L long along the slant)
    drop = design.length_mm * math.sin(math.radians(alpha) / 2)
    for mount, tip_gap in (("inner_line", d), ("axis", d + drop)):
        r = force.tip_force(design, [0.0], d, mount=mount, gravity=False)[0]
        gap = r.wall_y_mm - r.xy_mm[:, 1]  # the unbent inner line, base to tip
        assert gap[0] == pytest.approx(d, abs=1e-6)
        assert gap[-1] == pytest.approx(tip_gap, abs=0.01)
    with pytest.raises(ModelError) as err:
        force.tip_force(design, [0.0], d, mount="tip")
    assert err.value.parameter == "mount"


def test_the_arms_weight_changes_the_force_and_the_thin_arm_weighs_its_tip_force() -> None:
    d = Design(3.0)
    with_g, without = (
        force.tip_force(d, [200.0], 30.0, gravity=g)[-1].force_n for g in (True, False)
    )
    # hanging from its base, the weight pulls the bent arm back toward the vertical
    assert 0.0 < with_g < without
    assert force.arm_weight_n(d) == pytest.approx(with_g, rel=0.5)  # the paper's 3 deg arm
    assert force.arm_weight_n(Design(9.0)) < 27.0 / 24.0  # "over 24 times its weight"


def test_a_surface_beyond_the_reach_is_refused_with_the_reach() -> None:
    d = Design(9.0)
    top, reach = force.reach_mm(d)
    assert 80.0 < reach < d.length_mm and top == pytest.approx(pressure_limit(d).kpa)
    for far in (reach + 1.0, 190.0, 400.0):
        with pytest.raises(ModelError) as err:
            force.tip_force(d, [100.0], far)
        assert err.value.parameter == "distance_mm" and "reach" in str(err.value)
        assert f"{reach:.1f} mm" in str(err.value)
    near = force.tip_force(d, np.arange(0.0, top, 10.0), reach - 5.0, steps_per_100kpa=10)
    assert max(r.force_n for r in near) > 0.0  # just inside the reach, it touches


@pytest.mark.parametrize("bad", [-1.0, float("nan"), 1e4])
def test_surface_distance_outside_the_setup_raises(bad: float) -> None:
    with pytest.raises(ModelError) as err:
        force.tip_force(Design(9.0), 100.0, distance_mm=bad)
    assert err.value.parameter == "distance_mm"


def test_force_converges_with_the_load_step_and_friction_matters() -> None:
    d = Design(13.5)
    f20 = force.tip_force(d, 200.0, 30.0, steps_per_100kpa=20)[-1].force_n
    f80 = force.tip_force(d, 200.0, 30.0, steps_per_100kpa=80)[-1].force_n
    assert f20 == pytest.approx(f80, rel=0.03)
    d = Design(4.5)
    f0 = force.tip_force(d, 200.0, 10.0, friction=0.0)[-1].force_n
    f5 = force.tip_force(d, 200.0, 10.0, friction=0.5)[-1].force_n
    assert abs(f0 - f5) > 0.01 * f0


def test_fig_s11_chart_is_written(tmp_path) -> None:
    rows = {
        m: charts.force_grid(np.array([9.0]), (30.0,), np.array([0.0, 100.0, 200.0]), mount=m)
        for m in force.MOUNTS
    }
    out = tmp_path / "s11.png"
    charts.plot_fig_s11(rows, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [r.pressure_kpa for r in rows["axis"][(9.0, 30.0)]] == [0.0, 100.0, 200.0]


def test_cli_force_json_and_its_refusals(capsys) -> None:
    argv = ["force", "--alpha", "13.5", "--pressure", "200", "--distance", "10", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["force_n"] > 0 and out["carried_by"] in ("tip", "body")
    assert out["force_n"] == pytest.approx(out["tip_force_n"] + out["body_force_n"])
    assert out["mount"] == "inner_line" and out["gravity"] is True
    assert main([*argv, "--mount", "axis", "--no-gravity"]) == 0
    axis = json.loads(capsys.readouterr().out)
    assert axis["mount"] == "axis" and not axis["gravity"]
    assert not math.isclose(axis["force_n"], out["force_n"], rel_tol=0.05)
    assert main(["force", "--alpha", "9", "--pressure", "200", "--distance", "300"]) == 2
    assert "beyond the arm's reach" in capsys.readouterr().err
