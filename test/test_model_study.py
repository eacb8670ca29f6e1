"""Outside the paper's study: answered with a warning that it is extrapolated; the published
operating points the model does not answer say exactly why."""

import json

import pytest

from octogripper_ros.model import tables
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, study_warnings


@pytest.mark.parametrize(
    ("design", "words"),
    [
        (Design(9.0), []),
        (Design(3.0), []),
        (Design(13.5, K=1.75), []),
        (Design(1.0), ["alpha_deg=1"]),
        (Design(20.0), ["alpha_deg=20"]),
        (Design(30.0, K=3.5), ["alpha_deg=30", "K=3.5"]),
        (Design(1.0, tapered=False), []),  # the cylindrical arm: alpha only sets its radius
    ],
)
def test_designs_outside_the_study_are_flagged(design: Design, words: list[str]) -> None:
    got = study_warnings(design)
    assert len(got) == len(words)
    for w, text in zip(words, got, strict=True):
        assert text.startswith(w) and "extrapolated" in text


def test_the_command_line_answers_outside_the_study_with_the_warning(capsys) -> None:
    assert main(["curvature", "--alpha", "20", "--pressure", "150", "--json"]) == 0
    io = capsys.readouterr()
    out = json.loads(io.out)
    assert out["kappa_avg"] > 0 and out["warnings"] and "alpha_deg=20" in out["warnings"][0]
    assert "warning: alpha_deg=20" in io.err
    assert main(["curvature", "--alpha", "9", "--pressure", "150", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["warnings"] == []
    assert main(["curvature", "--alpha", "31", "--pressure", "150"]) == 2  # past the hard edge
    assert "alpha_deg" in capsys.readouterr().err


def test_published_operating_points_the_model_cannot_answer_say_why() -> None:
    with pytest.raises(ModelError) as err:  # K = 3 (the paper's K study) at 200 kPa
        tables.bend(Design(9.0, K=3.0), 200.0)
    assert "Gent locking" in err.value.reason and "clamped base" in err.value.reason
    with pytest.raises(ModelError) as err:  # the inflation line's 300 kPa on the 9 deg arm
        tables.bend(Design(9.0), 300.0)
    assert "281.6" in err.value.reason and "curvature peaks" in err.value.reason


def test_the_simulated_board_says_so_at_start_up() -> None:
    from octogripper_ros.sim.levels import SceneModels

    outside = SceneModels(("gas_volume",), 20.0, 0.0, 0.0).describe().splitlines()
    assert outside[0].startswith("warning: alpha_deg=20") and "extrapolated" in outside[0]
    inside = SceneModels(("gas_volume",), 9.0, 0.0, 0.0).describe()
    assert "warning" not in inside
