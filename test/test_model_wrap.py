"""Level 4 wrap: the rod inflating against a rigid disc, and the level-4 wrap pressure."""

import json

import numpy as np
import pytest

from octogripper_ros.model import tables, wrap
from octogripper_ros.model.cli import main
from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design

GRID = list(np.arange(0.0, 300.1, 20.0))
PEN_TOL_MM = 0.01  # node penalty: a node sits at most this deep in the object


@pytest.fixture(scope="module")
def path_45_60() -> list[wrap.WrapResult]:
    return wrap.wrap_contact(Design(4.5), GRID, 60.0)


def test_contact_never_penetrates(path_45_60) -> None:
    for w in path_45_60:
        c, r = np.array(w.centre_mm), w.object_radius_mm
        gap = np.hypot(*(w.xy_mm - c).T) - r
        assert gap.min() >= -PEN_TOL_MM and w.max_penetration_mm <= PEN_TOL_MM
        mid = 0.5 * (w.xy_mm[1:] + w.xy_mm[:-1])  # chords dip in by at most their sagitta
        ell = np.hypot(*np.diff(w.xy_mm, axis=0).T).max()
        assert (np.hypot(*(mid - c).T) - r).min() >= -(ell**2 / (8 * r) + PEN_TOL_MM)


def test_contact_grows_with_pressure_then_saturates(path_45_60) -> None:
    frac = np.array([w.contact_fraction for w in path_45_60])
    ang = np.array([w.wrap_angle_deg for w in path_45_60])
    p = np.array(GRID)
    assert np.all(frac[p <= 200] < 0.05)  # the arm touches, it does not lie on the object
    assert np.all(frac[p >= 240] > 0.35)  # it snaps on between 200 and 240 kPa
    assert np.all(np.diff(frac) >= -1.0 / 60)  # never loses more than one segment
    assert frac[-1] - frac[p == 260][0] < 0.05  # saturated: the tip curls on, off the object
    assert 60 < ang[-1] < 100 and np.all(np.diff(ang) > -2.0)
    for w in path_45_60:
        vals = [w.contact_fraction, w.wrap_angle_deg, w.normal_force_n, *w.resultant_n]
        assert np.all(np.isfinite(vals)) and np.all(np.isfinite(w.xy_mm))
        assert np.hypot(*w.resultant_n) <= w.normal_force_n + 1e-9
    assert path_45_60[0].normal_force_n == 0.0 and not path_45_60[0].contact.any()


def test_wrap_pressure_level4_against_level3() -> None:
    p3, p4 = [], []
    for r in (60.0, 100.0, 260.0):
        d = Design(4.5)
        p3.append(tables.wrap_pressure_kpa(d, r))
        p4.append(wrap.wrap_pressure_kpa(d, r)[0])
    # the same trend: smaller objects need more pressure; the clamped thick base and the tip
    # bridging off the object make the rod ask 40-80 kPa more than the curvature fit
    assert np.all(np.diff(p3) < 0) and np.all(np.diff(p4) < 0)
    assert all(40.0 <= b - a <= 90.0 for a, b in zip(p3, p4, strict=True))
    assert p4 == pytest.approx([250.0, 225.0, 200.0], abs=10.0)


def test_object_too_small_to_wrap_raises() -> None:
    for alpha, r in ((4.5, 30.0), (9.0, 60.0)):
        with pytest.raises(ModelError) as err:
            wrap.wrap_pressure_kpa(Design(alpha), r)
        assert err.value.parameter == "object_radius_mm" and "cannot be wrapped" in str(err.value)


@pytest.mark.parametrize("r", [0.0, -5.0, float("nan"), float("inf"), 2e4])
def test_impossible_radius_raises(r: float) -> None:
    with pytest.raises(ModelError) as err:
        wrap.wrap_contact(Design(9.0), [100.0], r)
    assert err.value.parameter == "object_radius_mm"


def test_unreachable_placement_and_bad_pressures_raise() -> None:
    d = Design(9.0)
    for touch in (-1.0, 190.0, float("nan")):
        with pytest.raises(ModelError) as err:
            wrap.wrap_contact(d, [100.0], 60.0, touch_mm=touch)
        assert err.value.parameter == "touch_mm"
    for p in ([200.0, 100.0], [-1.0], [400.0], [float("nan")]):
        with pytest.raises(ModelError) as err:
            wrap.wrap_contact(d, p, 60.0)
        assert err.value.parameter == "pressure_kpa"


def test_arm_does_not_jump_across_the_object() -> None:
    # placed mid-arm, a small object is pushed hard by the curling base; without the Newton
    # step limit the solve once leapt the whole arm to the object's near side (no contact)
    res = wrap.wrap_contact(Design(4.5), [200.0, 240.0, 300.0], 30.0, touch_mm=100.0)
    assert all(w.contact.any() for w in res)
    assert all(w.max_penetration_mm <= PEN_TOL_MM for w in res)


def test_cli_wrap_pressure_level4(capsys) -> None:
    base = ["wrap-pressure", "--alpha", "4.5", "--object-radius", "100", "--json"]
    assert main(base) == 0
    out3 = json.loads(capsys.readouterr().out)
    assert out3["level"] == 3
    assert main([*base, "--level", "4"]) == 0
    out4 = json.loads(capsys.readouterr().out)
    assert {"pressure_kpa", "level", "seconds", "contact_fraction", "wrap_angle_deg"} <= set(out4)
    assert out4["level"] == 4 and out4["pressure_kpa"] > out3["pressure_kpa"]
    assert main(["wrap-pressure", "--alpha", "9", "--object-radius", "30", "--level", "4"]) == 2
    assert "object_radius_mm" in capsys.readouterr().err
    assert main([*base, "--level", "2"]) == 2
    assert "level" in capsys.readouterr().err


def test_arm_curling_past_a_turn_raises_not_nan() -> None:
    # alpha = 0 (a 4.2 mm pencil) curls a full turn by ~190 kPa: without self-contact there is
    # no equilibrium to find, and the error says so instead of returning a tangled shape
    with pytest.raises(ConvergenceError) as err:
        wrap.wrap_contact(Design(0.0), [200.0], 5000.0)
    assert err.value.parameter == "pressure_kpa" and "turn" in str(err.value)
