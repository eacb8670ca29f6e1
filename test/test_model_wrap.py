"""Level 4 on a round object: the paper's curved-surface protocol (the rod with its soft suckers
and its weight, sucker 1 engaged, the vacuum after), the best pressure from it, the tip's curl
for small objects."""

import json

import numpy as np
import pytest

from octogripper_ros.model import tip_curl, wrap, wrap_estimates
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, sucker_layout

CURVED = 260.0  # the paper's curved surface (1/260 per mm)
PEN_TOL_MM = 0.01  # the skin's node penalty: a node sits at most this deep in the object
PUBLISHED_BEST_KPA = {4.5: 130.0, 9.0: 170.0}


@pytest.fixture(scope="module", params=[4.5, 9.0])
def path(request) -> wrap.WrapPath:
    return wrap.wrap_path(Design(request.param), CURVED)


def test_the_count_rises_to_every_sucker_at_the_best_pressure_and_the_arm_then_hugs(path) -> None:
    best, top = path.best()
    counts, p = path.counts, path.pressures_kpa
    assert 1 <= counts[0] <= 4  # a straight arm, sucker 1 engaged: only the base lies on it
    assert top == path.connected == 14  # "all suckers are engaged" at the best pressure
    assert np.all(counts[p < best] < top) and counts[p == best][0] == top
    # tighter than the object, the arm cannot pass through it: it hugs it, the count stays
    assert np.all(counts[p >= best] >= top - 1)
    assert 0.0 < best < p[-1]


def test_suckers_compress_within_their_cups_and_the_skin_stays_out(path) -> None:
    stroke = sucker_layout(path.design).infundibulum_height_mm
    for w in path.results:
        assert np.all(w.compression_mm >= 0) and np.all(w.compression_mm <= stroke + 0.05)
        assert w.touching_connected == int(np.sum(w.touching[:14]))
        # engaged: on the object or within the seal gap of it
        assert np.all(w.gap_mm[w.touching & (np.arange(len(w.gap_mm)) > 0)] <= wrap.SEAL_GAP_MM)
        cx, cy = w.centre_mm
        gap = np.hypot(w.xy_mm[:, 0] - cx, w.xy_mm[:, 1] - cy) - w.object_radius_mm
        assert gap.min() >= -PEN_TOL_MM
        assert np.isfinite([w.normal_force_n, w.wrap_deg]).all()


def test_model_against_the_published_best_pressures(path) -> None:
    # the paper: 130 kPa for alpha 4.5 deg, 170 kPa for 9 deg on the 1/260 surface, tested in
    # 10 kPa steps: the model is held to half a step
    alpha = path.design.alpha_deg
    assert path.best_kpa == pytest.approx(PUBLISHED_BEST_KPA[alpha], abs=5.0)


def test_the_arms_weight_is_what_lays_the_slender_arm_on_the_object() -> None:
    d = Design(4.5)
    grid = np.arange(100.0, 200.1, 5.0)
    weightless = wrap.wrap_contact(d, grid, CURVED, weight=False)
    best, top = wrap.best_pressure(grid, np.array([w.touching_connected for w in weightless]))
    assert top == 14 and best >= PUBLISHED_BEST_KPA[4.5] + 35.0  # the old model's miss
    assert wrap.wrap_path(d, CURVED).best_kpa < best - 30.0


def test_the_task_and_the_board_ask_the_same_model() -> None:
    t = wrap_estimates.load_wrap_table()
    assert t.constants == pytest.approx(wrap.model_constants())  # the table is not stale
    i, j = int(np.argmin(np.abs(t.alpha - 9.0))), int(np.argmin(np.abs(t.radius - CURVED)))
    direct, _ = wrap.wrap_pressure_kpa(Design(9.0), float(t.radius[j]))
    assert wrap.best_pressure_kpa(Design(9.0), float(t.radius[j])) == direct  # the task's
    assert wrap_estimates.wrap_table_pressure_kpa(Design(9.0), float(t.radius[j])) == pytest.approx(
        direct, abs=1e-6
    )
    assert t.best[i, j] == pytest.approx(direct, abs=1e-6)


def test_small_objects_the_slender_tip_curls_around_the_thick_one_cannot() -> None:
    small = wrap.grip(Design(4.5), 10.0)  # the paper's 20 mm test tube
    assert small.kind == "tip curl" and small.curl is not None and small.path is None
    assert small.curl.turn_deg >= 360.0 and small.curl.room_mm >= 10.0
    assert 0.0 < small.pressure_kpa <= 250.0  # within the sheet task's inflation
    assert wrap.best_pressure_kpa(Design(4.5), 2.5) == small.pressure_kpa  # 5 mm: caged too
    with pytest.raises(ModelError) as err:  # below the paper's smallest item: no grip
        wrap.grip(Design(4.5), 2.4)
    assert "smallest item" in err.value.reason
    with pytest.raises(ModelError) as err:
        wrap.grip(Design(9.0), 10.0)  # the 9 deg tip never turns a full turn
    assert err.value.parameter == "object_radius_mm"
    assert "by the suckers" in err.value.reason and "no closed curl" in err.value.reason
    with pytest.raises(ModelError) as err:
        tip_curl.grip_kpa(Design(4.5), 40.0)  # bigger than the loop: the suckers' job
    assert "too big for the tip's curl" in err.value.reason
    assert wrap.grip(Design(4.5), 100.0).kind == "suckers"


@pytest.mark.parametrize("r", [0.0, -5.0, float("nan"), float("inf"), 2e4])
def test_impossible_radius_raises(r: float) -> None:
    with pytest.raises(ModelError) as err:
        wrap.wrap_contact(Design(9.0), [100.0], r)
    assert err.value.parameter == "object_radius_mm"
    for fn in (wrap.best_pressure_kpa, wrap_estimates.wrap_table_pressure_kpa):
        with pytest.raises(ModelError) as err:
            fn(Design(9.0), r)
        assert err.value.parameter == "object_radius_mm"


def test_bad_pressures_raise() -> None:
    d = Design(9.0)
    for p in ([200.0, 100.0], [-1.0], [400.0], [float("nan")]):
        with pytest.raises(ModelError) as err:
            wrap.wrap_contact(d, p, 60.0)
        assert err.value.parameter == "pressure_kpa"


def test_cli_wrap_pressure_level4(capsys) -> None:
    base = ["wrap-pressure", "--alpha", "9", "--object-radius", "260", "--json"]
    assert main(base) == 0  # level 4 by default: the task's answer
    out4 = json.loads(capsys.readouterr().out)
    assert {"pressure_kpa", "level", "seconds", "engaged", "grip"} <= set(out4)
    assert out4["level"] == 4 and out4["grip"] == "suckers" and out4["engaged"] == 14
    assert main(["wrap-pressure", "--alpha", "4.5", "--object-radius", "10", "--json"]) == 0
    curl = json.loads(capsys.readouterr().out)
    assert curl["grip"] == "tip curl" and curl["room_mm"] >= 10.0
    assert main(["wrap-pressure", "--alpha", "9", "--object-radius", "10"]) == 2
    assert "object_radius_mm" in capsys.readouterr().err
    assert main([*base, "--level", "2"]) == 2
    assert "level" in capsys.readouterr().err
