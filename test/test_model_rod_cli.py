"""Level 4 rod with wall contact, and the octogripper-model command line."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from octogripper_ros.model import rod, tables
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design

ROOT = Path(__file__).resolve().parents[1]


def test_free_rod_reproduces_level3() -> None:
    for alpha in (3.0, 9.0, 13.5):
        d = Design(alpha)
        b3, b4 = tables.bend(d, 200.0), rod.bend(d, 200.0)
        assert b4.kappa_avg == pytest.approx(b3.kappa_avg, rel=0.01)
        assert np.hypot(*np.subtract(b4.tip_xy_mm, b3.tip_xy_mm)) < 1.0


def test_wall_force_rises_with_pressure_and_alpha() -> None:
    f_p = [r.force_n for r in rod.wall_force(Design(9.0), [100.0, 150.0, 200.0, 250.0])]
    assert np.all(np.diff(f_p) > 0) and f_p[0] >= 0
    f_a = [rod.wall_force(Design(a), 200.0)[-1].force_n for a in (4.5, 9.0, 13.5)]
    assert np.all(np.diff(f_a) > 0)
    assert all(np.isfinite(f) for f in f_p + f_a)


def test_no_force_before_the_arm_reaches_the_wall() -> None:
    r = rod.wall_force(Design(3.0), 20.0)[-1]
    assert r.force_n == 0.0 and not r.contact.any()


def test_body_not_only_the_tip_meets_the_wall_at_large_alpha() -> None:
    r = rod.wall_force(Design(13.5), 200.0)[-1]
    idx = np.flatnonzero(r.contact)
    assert idx.size > 0 and idx.min() < len(r.contact) - 5
    assert np.max(r.xy_mm[:, 1]) <= 30.0 + 0.01  # the wall blocks: penetration stays tiny


def test_wall_inside_the_arm_raises() -> None:
    with pytest.raises(ModelError) as err:
        rod.wall_force(Design(13.5), 100.0, distance_mm=20.0)
    assert err.value.parameter == "distance_mm"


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
        ["force", "--alpha", "9", "--pressure", "200", "--distance", "30", "--json"], capsys
    )
    assert out["force_n"] > 0
    out = _json(["wrap-pressure", "--alpha", "4.5", "--object-radius", "30", "--json"], capsys)
    assert 0 < out["pressure_kpa"] < 300


def test_cli_error_names_the_input(capsys) -> None:
    assert main(["curvature", "--alpha", "9", "--pressure", "900"]) == 2
    assert "pressure_kpa" in capsys.readouterr().err
    assert main(["curvature", "--alpha", "9", "--pressure", "100", "--K", "1"]) == 2
    assert "K=" in capsys.readouterr().err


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


def test_wall_force_converges_with_the_load_step_and_friction_matters() -> None:
    d = Design(13.5)
    f20 = rod.wall_force(d, 240.0, steps_per_100kpa=20)[-1].force_n
    f80 = rod.wall_force(d, 240.0, steps_per_100kpa=80)[-1].force_n
    assert f20 == pytest.approx(f80, rel=0.03)
    # friction along the wall changes the blocked force (a few % where the arm slides most)
    d = Design(4.5)
    f0 = rod.wall_force(d, 250.0, friction=0.0)[-1].force_n
    f5 = rod.wall_force(d, 250.0, friction=0.5)[-1].force_n
    assert abs(f0 - f5) > 0.01 * f0
