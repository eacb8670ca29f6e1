"""Level 4 pull-off, predicted: the suckers' holds (vacuum over their openings), the arm's
compliance, the peel; the tapered arm against the cylindrical one, as the paper compares them."""

import json
from typing import Any

import numpy as np
import pytest

from octogripper_ros.model import pulloff, pulloff_table
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.suckers import hold_n

PUBLISHED_FLAT_N = {4.5: 1.31, 9.0: 6.59}  # the paper's flat smooth pull-off at -80 kPa
PUBLISHED_CYLINDER_9_N = 5.61


@pytest.fixture(scope="module")
def flat() -> dict[tuple[float, bool], pulloff.PullOff]:
    return {(a, t): pulloff.pull_off(Design(a, tapered=t)) for a, t in ((9.0, True), (9.0, False))}


def test_a_sealed_cup_holds_the_vacuum_over_its_opening() -> None:
    d = Design(4.5)
    full, half = hold_n(d, -80.0), hold_n(d, -40.0)
    assert full[0] == pytest.approx(80e-3 * np.pi * (0.5 * 11.47) ** 2 / 4, rel=0.01)  # 2.07 N
    assert np.allclose(half, full / 2) and np.all(full[14:] == 0.0)  # passive: hold nothing
    for bad in (-120.0, 5.0, float("nan")):
        with pytest.raises(ModelError) as err:
            hold_n(d, bad)
        assert err.value.parameter == "vacuum_kpa"


def test_the_tapered_arm_peels_sucker_by_sucker_and_holds_more(flat) -> None:
    tapered, cylinder = flat[(9.0, True)], flat[(9.0, False)]
    assert tapered.sealed == tapered.connected == 14 == cylinder.sealed
    assert tapered.peel == "stair-step" and len(tapered.releases) >= 10
    assert max(r.cups for r in tapered.releases) <= 2  # one (or two) at a time: the steps
    # the cylinder's cascade: a larger share of its cups goes in one event
    assert max(r.cups for r in cylinder.releases) > max(r.cups for r in tapered.releases)
    assert tapered.peak_n > cylinder.peak_n  # the paper: 6.59 N against 5.61 N
    for r in tapered.releases:  # each let-go drops the force
        assert r.force_after_n < r.force_before_n
    assert np.all(np.isfinite(tapered.force_n)) and tapered.lift_mm[0] == 0.0


def test_predicted_flat_pull_off_against_the_paper(flat) -> None:
    # predictions (nothing fitted to them): within 30 % of the published forces
    assert flat[(9.0, True)].peak_n == pytest.approx(PUBLISHED_FLAT_N[9.0], rel=0.3)
    assert pulloff_table.flat_pull_off_n(Design(4.5)) == pytest.approx(
        PUBLISHED_FLAT_N[4.5], rel=0.3
    )


def test_the_shipped_table_is_level_4_at_its_grid_points(flat) -> None:
    t = pulloff_table.load_pulloff_table()
    assert t.constants == pytest.approx(pulloff_table.model_constants())  # not stale
    assert pulloff_table.flat_pull_off_n(Design(9.0)) == pytest.approx(
        flat[(9.0, True)].peak_n, rel=1e-6
    )
    assert np.all(np.isfinite(t.force_n)) and np.all(np.diff(t.force_n) > 0)  # thicker: more


def test_inputs_the_scene_cannot_take_are_refused() -> None:
    d = Design(9.0)
    cases: list[tuple[dict[str, Any], str]] = [
        ({"surface": "flat", "pressure_kpa": 100.0}, "pressure_kpa"),
        ({"surface": "flat", "object_radius_mm": 100.0}, "object_radius_mm"),
        ({"surface": "curved"}, "object_radius_mm"),
        ({"surface": "curved", "object_radius_mm": -1.0}, "object_radius_mm"),
        ({"surface": "wall"}, "surface"),
        ({"vacuum_kpa": -200.0}, "vacuum_kpa"),
        ({"surface": "curved", "object_radius_mm": 260.0, "pressure_kpa": 400.0}, "pressure_kpa"),
    ]
    for kwargs, name in cases:
        with pytest.raises(ModelError) as err:
            pulloff.pull_off(d, **kwargs)
        assert err.value.parameter == name


def test_cli_pull_off(capsys) -> None:
    argv = ["pull-off", "--alpha", "9", "--cylinder", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"force_n", "peel", "curve", "releases", "sealed", "warnings"} <= set(out)
    assert out["tapered"] is False and out["force_n"] > 0
    assert len(out["curve"]["lift_mm"]) == len(out["curve"]["force_n"]) > 10
    assert main(["pull-off", "--alpha", "9", "--pressure", "100"]) == 2
    assert "uninflated" in capsys.readouterr().err
    assert main(["pull-off", "--alpha", "9", "--surface", "curved"]) == 2
    assert "object_radius_mm" in capsys.readouterr().err
