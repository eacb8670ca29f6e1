"""Level 4: the free rod, and the command line."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from octogripper_ros.model import rod, tables
from octogripper_ros.model.cli import main
from octogripper_ros.model.geometry import Design

ROOT = Path(__file__).resolve().parents[1]


def test_free_rod_reproduces_level3() -> None:
    for alpha in (3.0, 9.0, 13.5):
        d = Design(alpha)
        b3, b4 = tables.bend(d, 200.0), rod.bend(d, 200.0)
        assert b4.kappa_avg == pytest.approx(b3.kappa_avg, rel=0.01)
        assert np.hypot(*np.subtract(b4.tip_xy_mm, b3.tip_xy_mm)) < 1.0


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
