"""Geometry of the paper's actuator (actuator geometry, suckers) and its input validation."""

import math

import numpy as np
import pytest

from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, chamber_volume_mm3, sucker_layout
from octogripper_ros.model.material import Material


def test_outer_radius_follows_the_taper() -> None:
    d = Design(alpha_deg=9.0)
    assert d.r_o(0.0) == pytest.approx(4.2)
    assert d.r_o(200.0) == pytest.approx(4.2 + 200.0 * math.tan(math.radians(4.5)))
    assert d.base_radius_mm == pytest.approx(19.9403, abs=1e-3)


def test_chamber_fraction_is_exactly_five_percent_everywhere() -> None:
    for alpha in (3.0, 7.5, 13.5):
        for K in (1.75, 2.0, 3.0):
            d = Design(alpha_deg=alpha, K=K)
            z = np.linspace(0, 200, 11)
            np.testing.assert_allclose(
                d.chamber_area_mm2(z) / d.outer_area_mm2(z), 0.05, rtol=1e-12
            )
            np.testing.assert_allclose(d.r_o(z) / (d.r_o(z) - d.r_i(z)), K, rtol=1e-12)


def test_chamber_volume_is_the_integral_of_the_chamber_area() -> None:
    for d in (Design(3.0), Design(13.5), Design(9.0, tapered=False), Design(0.0)):
        z = np.linspace(0, d.length_mm, 20001)
        a = d.chamber_area_mm2(z)
        numeric = float(np.sum(0.5 * (a[1:] + a[:-1]) * np.diff(z)))
        assert chamber_volume_mm3(d) == pytest.approx(numeric, rel=1e-6)


def test_cylindrical_counterpart_has_the_base_radius() -> None:
    d = Design(alpha_deg=9.0, tapered=False)
    np.testing.assert_allclose(d.r_o(np.array([0.0, 100.0, 200.0])), Design(9.0).base_radius_mm)


def test_sucker_formulas() -> None:
    d = Design(alpha_deg=9.0)
    s = sucker_layout(d)
    rl = d.base_radius_mm
    c = rl * math.cos(math.radians(4.5))
    assert len(s.z_mm) == 17 and int(s.active.sum()) == 14
    assert s.z_mm[0] == pytest.approx(200 - 1.25 * c)
    assert s.z_mm[1] == pytest.approx(200 + c * 4 / 100 - 17 * c * 2 / 25 - 29 * c / 50)
    np.testing.assert_allclose(s.outer_diameter_mm, d.r_o(s.z_mm))
    np.testing.assert_allclose(s.infundibulum_height_mm, s.outer_diameter_mm / 4)
    np.testing.assert_allclose(s.inner_diameter_mm, s.outer_diameter_mm / 2)
    assert np.all(np.diff(s.outer_diameter_mm) < 0)  # shrinking toward the tip
    assert not s.active[-3:].any()  # the 3 smallest are passive
    cyl = sucker_layout(Design(alpha_deg=9.0, tapered=False))
    assert len(cyl.z_mm) == 14
    assert 14 * cyl.outer_diameter_mm[0] ** 2 == pytest.approx(np.sum(s.outer_diameter_mm**2))
    np.testing.assert_allclose(cyl.x_mm, 67 / 50 * rl)
    assert cyl.z_mm[3] == pytest.approx(s.z_mm[3] - 0.6 * rl * 3)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"alpha_deg": -1.0}, "alpha_deg"),
        ({"alpha_deg": 80.0}, "alpha_deg"),
        ({"alpha_deg": float("nan")}, "alpha_deg"),
        ({"alpha_deg": 9.0, "K": 1.0}, "K"),
        ({"alpha_deg": 9.0, "K": 0.5}, "K"),
        ({"alpha_deg": 9.0, "K": 1.5}, "K"),  # chamber does not fit between R_m >= 0 and R_i
        ({"alpha_deg": 9.0, "chamber_fraction": 0.0}, "chamber_fraction"),
        ({"alpha_deg": 9.0, "beta_deg": 400.0}, "beta_deg"),
    ],
)
def test_bad_designs_raise_naming_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(ModelError) as err:
        Design(**kwargs)
    assert err.value.parameter == name
    assert name in str(err.value)


def test_material_gent_locks_and_neo_hookean_does_not() -> None:
    gent = Material()
    lam = gent.locking_stretch()
    assert 3.5 < lam < 4.0  # lambda^2 + 2/lambda - 3 = 12
    assert math.isinf(Material(jm=None).locking_stretch())
    with pytest.raises(ModelError, match="stretch"):
        gent.uniaxial_nominal_stress_kpa(lam * 1.01)
    # small-strain slope of the nominal stress is E = 3 mu
    s = gent.uniaxial_nominal_stress_kpa(1.0 + 1e-6)
    assert float(s) / 1e-6 == pytest.approx(3 * 195.0, rel=1e-4)
