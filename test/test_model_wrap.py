"""Level 4 on a round object: the rod with its soft suckers, and the wrap pressure from it."""

import json

import numpy as np
import pytest

from octogripper_ros.model import wrap, wrap_estimates
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, sucker_layout

CURVED = 260.0  # the paper's curved surface (1/260 per mm)
PEN_TOL_MM = 0.01  # the skin's node penalty: a node sits at most this deep in the object


@pytest.fixture(scope="module", params=[4.5, 9.0])
def path(request) -> wrap.WrapPath:
    return wrap.wrap_path(Design(request.param), CURVED)


def test_touching_window_has_a_physical_width_and_a_peak(path: wrap.WrapPath) -> None:
    lo, hi, top = path.best_window()
    counts, p = path.counts, path.pressures_kpa
    assert counts[0] in (1, 2)  # laid on its base sucker, the straight arm touches there only
    assert top >= 9 and hi - lo >= 5.0  # within one sucker of the most: a window, not a point
    assert np.all(counts[(p >= lo) & (p <= hi)] >= top - 1)
    i = int(np.argmax(counts))
    assert np.all(counts[: i + 1] <= top) and counts[-1] < top / 2  # curled tighter: off again
    assert 0.0 < path.best_kpa < p[-1]


def test_suckers_compress_within_their_cups_and_the_skin_stays_out(path: wrap.WrapPath) -> None:
    stroke = sucker_layout(path.design).infundibulum_height_mm
    for w in path.results:
        if not w.held:
            continue
        assert np.all(w.compression_mm >= 0) and np.all(w.compression_mm <= stroke + 0.05)
        assert w.touching_connected == int(np.sum(w.touching[:14]))
        cx, cy = w.centre_mm
        gap = np.hypot(w.xy_mm[:, 0] - cx, w.xy_mm[:, 1] - cy) - w.object_radius_mm
        assert gap.min() >= -PEN_TOL_MM
        assert np.isfinite([w.normal_force_n, w.lift_mm]).all()


def test_model_against_the_published_best_pressures() -> None:
    # the paper: 170 kPa for alpha 9 deg, 130 kPa for 4.5 deg on the 1/260 surface. The model
    # meets 9 deg; for 4.5 deg its free tip (88 mm past the last sucker, curling ~3x tighter
    # than the base) props the object off the row until ~180 kPa (docs/MODEL.md).
    p9, _ = wrap.wrap_pressure_kpa(Design(9.0), CURVED)
    p45, _ = wrap.wrap_pressure_kpa(Design(4.5), CURVED)
    assert p9 == pytest.approx(170.0, abs=10.0)
    assert 130.0 < p45 < 200.0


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


def test_smaller_objects_need_more_pressure_and_too_small_ones_are_refused() -> None:
    for alpha in (4.5, 9.0):
        d = Design(alpha)
        # (the table of level 4's answers: the trend over the grid, fast)
        assert wrap_estimates.wrap_table_pressure_kpa(
            d, 40.0
        ) > wrap_estimates.wrap_table_pressure_kpa(d, 1e3)
        with pytest.raises(ModelError) as err:
            wrap_estimates.wrap_table_pressure_kpa(d, 16.0)
        assert err.value.parameter == "object_radius_mm" and "cannot be held" in str(err.value)
    with pytest.raises(ModelError) as err:
        wrap.wrap_pressure_kpa(Design(4.5), 20.0)
    assert err.value.parameter == "object_radius_mm" and "cannot be held" in str(err.value)


@pytest.mark.parametrize("r", [0.0, -5.0, float("nan"), float("inf"), 2e4])
def test_impossible_radius_raises(r: float) -> None:
    with pytest.raises(ModelError) as err:
        wrap.wrap_contact(Design(9.0), [100.0], r)
    assert err.value.parameter == "object_radius_mm"
    for fn in (wrap.best_pressure_kpa, wrap_estimates.wrap_table_pressure_kpa):
        with pytest.raises(ModelError) as err:
            fn(Design(9.0), r)
        assert err.value.parameter == "object_radius_mm"


def test_an_object_smaller_than_the_suckers_is_refused_at_once() -> None:
    with pytest.raises(ModelError) as err:
        wrap.best_pressure_kpa(Design(4.5), 1.0)  # what the task node asks at start-up
    assert err.value.parameter == "object_radius_mm" and "smallest connected sucker" in str(
        err.value
    )


def test_bad_pressures_and_press_raise() -> None:
    d = Design(9.0)
    for p in ([200.0, 100.0], [-1.0], [400.0], [float("nan")]):
        with pytest.raises(ModelError) as err:
            wrap.wrap_contact(d, p, 60.0)
        assert err.value.parameter == "pressure_kpa"
    for f in (0.0, -1.0, float("nan"), 100.0):
        with pytest.raises(ModelError) as err:
            wrap.wrap_contact(d, [0.0], 60.0, press_n=f)
        assert err.value.parameter == "press_n"


def test_cli_wrap_pressure_level4(capsys) -> None:
    base = ["wrap-pressure", "--alpha", "9", "--object-radius", "260", "--json"]
    assert main(base) == 0  # level 4 by default: the task's answer
    out4 = json.loads(capsys.readouterr().out)
    assert {"pressure_kpa", "level", "seconds", "window_kpa", "touching"} <= set(out4)
    lo, hi = out4["window_kpa"]
    assert out4["level"] == 4 and lo <= out4["pressure_kpa"] <= hi
    assert main(["wrap-pressure", "--alpha", "9", "--object-radius", "10", "--level", "4"]) == 2
    assert "object_radius_mm" in capsys.readouterr().err
    assert main([*base, "--level", "2"]) == 2
    assert "level" in capsys.readouterr().err
