"""Level 4: the free rod, the tip-force scene as the paper ran it, and the command line."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from octogripper_ros.model import charts, force, rod, tables
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design

ROOT = Path(__file__).resolve().parents[1]
PATH = [50.0, 100.0, 150.0, 200.0]
PEN_TOL_MM = 0.01


@pytest.fixture(scope="module")
def paths() -> dict[tuple[float, float], list[force.ForceResult]]:
    setups = ((3.0, 30.0), (9.0, 30.0), (13.5, 30.0), (13.5, 10.0))
    return {(a, d): force.tip_force(Design(a), PATH, d) for a, d in setups}


def test_free_rod_reproduces_level3() -> None:
    for alpha in (3.0, 9.0, 13.5):
        d = Design(alpha)
        b3, b4 = tables.bend(d, 200.0), rod.bend(d, 200.0)
        assert b4.kappa_avg == pytest.approx(b3.kappa_avg, rel=0.01)
        assert np.hypot(*np.subtract(b4.tip_xy_mm, b3.tip_xy_mm)) < 1.0


def test_the_widest_arm_at_the_nearest_surface_answers_and_never_cuts_it(paths) -> None:
    # d is the gap from the base's sucker-side skin: alpha 13.5 (base radius 27.9 mm) at 10 mm
    # was refused when d was counted from the axis
    for (alpha, d), res in paths.items():
        wall = Design(alpha).base_radius_mm + d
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


def test_fig_s11_chart_is_written(tmp_path: Path) -> None:
    grid = charts.force_grid(np.array([9.0]), (30.0,), np.array([0.0, 100.0, 200.0]))
    out = tmp_path / "s11.png"
    charts.plot_fig_s11(grid, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [r.pressure_kpa for r in grid[(9.0, 30.0)]] == [0.0, 100.0, 200.0]


def _json(argv: list[str], capsys) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_cli_curvature_json_keys(capsys) -> None:
    out = _json(["curvature", "--alpha", "9", "--pressure", "200", "--json"], capsys)
    assert {"kappa_min", "kappa_avg", "kappa_max", "level", "seconds"} <= out.keys()
    assert out["level"] == 3 and out["kappa_min"] < out["kappa_avg"] < out["kappa_max"]
    out1 = _json(
        ["curvature", "--alpha", "9", "--pressure", "200", "--level", "1", "--json"], capsys
    )
    assert out1["level"] == 1 and out1["kappa_avg"] < out["kappa_avg"] / 4


def test_cli_force_and_wrap_json_keys(capsys) -> None:
    out = _json(
        ["force", "--alpha", "13.5", "--pressure", "200", "--distance", "10", "--json"], capsys
    )
    assert out["force_n"] > 0 and out["carried_by"] in ("tip", "body")
    assert out["force_n"] == pytest.approx(out["tip_force_n"] + out["body_force_n"])
    argv = ["wrap-pressure", "--alpha", "9", "--object-radius", "260", "--level", "3", "--json"]
    out = _json(argv, capsys)
    assert 0 < out["pressure_kpa"] < 300 and out["level"] == 3
    assert out["curvature_fit_kpa"] < out["pressure_kpa"]


def test_cli_error_names_the_input(capsys) -> None:
    assert main(["curvature", "--alpha", "9", "--pressure", "900"]) == 2
    assert "pressure_kpa" in capsys.readouterr().err
    assert main(["curvature", "--alpha", "9", "--pressure", "100", "--K", "1"]) == 2
    assert "K=" in capsys.readouterr().err
    assert main(["force", "--alpha", "9", "--pressure", "nan"]) == 2
    assert "pressure_kpa=nan" in capsys.readouterr().err


def test_cli_map_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "fig3.png"
    assert main(["map", "--out", str(out), "--no-force", "--step", "50"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_python_dash_m_runs_the_command() -> None:
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "octogripper_ros.model",
            "curvature",
            "--alpha",
            "3",
            "--pressure",
            "200",
            "--json",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["kappa_avg"] > 0
