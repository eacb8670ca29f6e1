"""Shape utilities: circle fits, the inner line, the 40-segment average."""

import math

import numpy as np
import pytest

from octogripper_ros.model import beam
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.shape import (
    bend_from_section,
    fit_circle_curvatures,
    line_strip_points_m,
    self_contact_clearance_mm,
)


def test_circle_fit_recovers_radius_and_sign_and_is_stable_when_straight() -> None:
    t = np.linspace(0.2, 0.5, 7)
    arc = np.stack(
        [
            np.column_stack([20 * np.cos(t), 20 * np.sin(t)]),  # ccw: +1/20
            np.column_stack([20 * np.cos(-t), 20 * np.sin(-t)]),  # cw: -1/20
            np.column_stack([t * 10, 3 + 0 * t]),
        ]
    )  # straight
    k = fit_circle_curvatures(arc)
    np.testing.assert_allclose(k, [0.05, -0.05, 0.0], atol=1e-10)


def test_uniform_curvature_gives_a_circle_and_the_right_average() -> None:
    d = Design(alpha_deg=0.0)  # R_o constant = 4.2, so kappa is uniform
    b = bend_from_section(d, 100.0, 0.042, 1.0, 5.0, level=2)
    assert b.kappa_min == pytest.approx(0.01, rel=1e-9)
    assert b.kappa_max == pytest.approx(0.01, rel=1e-9)
    # 200 mm at radius 100 mm: the tip has turned 2 rad; on the circle about (0, 4.2 + 100)
    tip = np.array(b.tip_xy_mm)
    assert np.linalg.norm(tip - [0.0, 104.2]) == pytest.approx(100.0, rel=1e-9)


def test_a_shape_through_itself_is_refused() -> None:
    # radius 20 mm: 10 rad, one and a half turns of a 4.2 mm arm around a 20 mm circle
    with pytest.raises(ModelError) as err:
        bend_from_section(Design(alpha_deg=0.0), 100.0, 0.21, 1.0, 5.0, level=2)
    assert err.value.parameter == "pressure_kpa" and "curls into itself" in err.value.reason
    b = bend_from_section(Design(alpha_deg=0.0), 100.0, 0.042, 1.0, 5.0, level=2)
    assert self_contact_clearance_mm(Design(alpha_deg=0.0), b.inner_line_xy_mm) > 0


def test_tapered_arm_curls_tighter_at_the_tip() -> None:
    b = bend_from_section(Design(9.0), 200.0, 0.2, 0.95, 14.0, level=2)
    assert b.kappa_min < b.kappa_avg < b.kappa_max
    assert b.kappa_per_mm[0] == pytest.approx(b.kappa_max, rel=0.1)  # z = 0 is the tip
    assert np.all(np.diff(b.kappa_per_mm) < 0)
    d = Design(9.0)
    assert b.kappa_avg == pytest.approx(0.2 * d.mean_inverse_radius_per_mm(), rel=2e-3)
    assert len(b.z_mm) == 41 and len(b.segment_kappa_per_mm) == 40


def test_unpressurised_arm_is_straight_along_its_taper() -> None:
    d = Design(9.0)
    b = beam.bend(d, 0.0)
    assert abs(b.kappa_max) < 1e-12
    half = math.radians(4.5)
    assert b.tip_xy_mm[0] == pytest.approx(200.0 * math.cos(half), rel=1e-9)
    assert b.tip_xy_mm[1] == pytest.approx(d.base_radius_mm - 200.0 * math.sin(half), rel=1e-9)


def test_line_strip_points_run_base_to_tip_in_metres() -> None:
    b = bend_from_section(Design(9.0), 200.0, 0.2, 0.95, 14.0, level=3)
    pts = line_strip_points_m(b)
    assert pts.shape[1] == 3 and np.all(pts[:, 2] == 0.0)
    np.testing.assert_allclose(pts[0, :2] * 1e3, b.inner_line_xy_mm[0])
    np.testing.assert_allclose(pts[-1, :2] * 1e3, b.tip_xy_mm)
