"""Level 3 tables against level 2, the published trends, and the sim's bend() contract."""

import numpy as np
import pytest

from octogripper_ros.model import tables, wrap_estimates
from octogripper_ros.model.calibration import CURVATURE_GAIN, PUBLISHED_200KPA_K2
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.material import Material
from octogripper_ros.model.section_fe import solve_section

# level 3 vs level 2 at h = 0.2: the mesh difference (tables are built at h = 0.05) plus the
# interpolation; the chamber volume converges slower with the mesh than the curvature
TABLE_TOL = 0.03
VOLUME_TOL = 0.05


def test_one_calibration_constant_and_published_points_within_ten_percent() -> None:
    assert 0.7 < CURVATURE_GAIN < 1.0
    for alpha, pub in PUBLISHED_200KPA_K2.items():
        k = tables.bend(Design(alpha), 200.0).kappa_avg
        assert k == pytest.approx(pub, rel=0.10)


@pytest.mark.parametrize(("K", "p"), [(2.0, 200.0), (2.0, 137.0), (2.3, 163.0), (1.8, 222.0)])
def test_tables_agree_with_level2(K: float, p: float) -> None:
    s = tables.section_at(Design(9.0, K=K), p)
    r = solve_section([p], K=K, h=0.2)
    assert s["g"] == pytest.approx(r.g[0], rel=TABLE_TOL)
    assert s["lambda_inner"] == pytest.approx(r.lambda_inner[0], rel=0.005)
    assert s["cavity_volume_ratio"] == pytest.approx(r.cavity_volume_ratio[0], rel=VOLUME_TOL)
    assert s["bending_stiffness"] == pytest.approx(r.bending_stiffness[0], rel=TABLE_TOL)


def test_published_trends() -> None:
    k_alpha = [tables.bend(Design(a), 200.0).kappa_avg for a in np.arange(3.0, 13.6, 1.5)]
    assert np.all(np.diff(k_alpha) < 0)  # falls as alpha grows
    k_p = [tables.bend(Design(9.0), p).kappa_avg for p in range(0, 260, 20)]
    assert np.all(np.diff(k_p) > 0)  # rises with pressure
    k_k = [tables.bend(Design(9.0, K=k), 180.0).kappa_avg for k in (1.75, 2.0, 2.5, 3.0)]
    assert np.all(np.diff(k_k) > 0)  # rises as the chamber nears the skin
    b = tables.bend(Design(9.0), 200.0)
    assert b.kappa_min < b.kappa_avg < b.kappa_max  # the tip curls tighter than the base


def test_bend_contract_for_the_sim() -> None:
    d = Design(4.5)
    b = tables.bend(d, 250.0)
    assert b.kappa_per_mm.shape == b.z_mm.shape and len(b.z_mm) >= 41
    assert np.all(np.isfinite(b.kappa_per_mm)) and np.all(np.isfinite(b.inner_line_xy_mm))
    assert b.cavity_volume_ratio > 10.0  # the chamber balloons: the gas volume is not fixed
    assert tables.bend(d, 0.0).cavity_volume_ratio == pytest.approx(1.0, abs=1e-6)
    # the alpha = 4.5 arm at 250 kPa curls past a full turn (the paper's spiral)
    total_turn = float(np.sum(b.segment_kappa_per_mm) * b.lambda_inner * 200.0 / 40)
    assert total_turn > 2 * np.pi
    cyl = tables.bend(Design(9.0, tapered=False), 200.0)
    assert cyl.kappa_max == pytest.approx(cyl.kappa_min, rel=1e-6)


@pytest.mark.parametrize(
    ("design", "p", "name"),
    [
        (Design(9.0), 400.0, "pressure_kpa"),
        (Design(9.0), -5.0, "pressure_kpa"),
        (Design(9.0), float("nan"), "pressure_kpa"),
        (Design(9.0, K=4.0), 100.0, "K"),
        (Design(9.0, material=Material(jm=None)), 100.0, "material"),
        (Design(9.0, chamber_fraction=0.08), 100.0, "chamber_fraction"),
    ],
)
def test_bend_outside_the_tables_raises_naming_the_input(
    design: Design, p: float, name: str
) -> None:
    with pytest.raises(ModelError) as err:
        tables.bend(design, p)
    assert err.value.parameter == name


def test_curvature_fit_matches_object_curvature() -> None:
    d = Design(4.5)
    p_small = wrap_estimates.curvature_fit_pressure_kpa(d, 30.0)
    p_big = wrap_estimates.curvature_fit_pressure_kpa(d, 80.0)
    assert 0 < p_big < p_small <= tables.max_pressure_kpa(d)
    b = tables.bend(d, p_small)
    assert 1 / b.kappa_max < 30.0 < 1 / b.kappa_min  # the object's curvature is inside the range
    with pytest.raises(ModelError) as err:
        wrap_estimates.curvature_fit_pressure_kpa(d, 1.0)
    assert err.value.parameter == "object_radius_mm"


def test_clamp_keeps_a_noisy_control_loop_alive() -> None:
    d = Design(9.0)
    assert tables.bend(d, -0.3, clamp=True).kappa_max == pytest.approx(0.0, abs=1e-12)
    top = tables.bend(d, tables.max_pressure_kpa(d))
    assert tables.bend(d, 1e4, clamp=True).kappa_avg == pytest.approx(top.kappa_avg)
    with pytest.raises(ModelError):
        tables.bend(d, float("nan"), clamp=True)


def test_shipped_table_is_small_and_matches_the_calibration_literal() -> None:
    from importlib import resources

    path = resources.files("octogripper_ros.model") / "data" / tables.TABLE_FILE
    with resources.as_file(path) as f:
        assert f.stat().st_size < 64 * 1024
        with np.load(f) as z:
            assert float(z["gain"]) == pytest.approx(CURVATURE_GAIN, abs=1e-4)
            assert float(z["h"]) == pytest.approx(0.05)
    t = tables.load_table()
    assert np.all(np.isfinite(t.data["g"])) and np.all(t.p_max >= 195.0)
    with resources.as_file(
        resources.files("octogripper_ros.model") / "data" / wrap_estimates.WRAP_TABLE_FILE
    ) as f:
        assert f.stat().st_size < 64 * 1024


def test_table_builder_worker_runs_on_a_coarse_mesh() -> None:
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "scripts" / "build_model_tables.py"
    spec = importlib.util.spec_from_file_location("build_model_tables", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    K, rows, _ = mod.section_row((2.0, 0.3))
    assert K == 2.0 and set(rows) == set(mod.FIELDS)
    t = tables.load_table()
    n = len(rows["g"])
    assert n >= 50  # reaches past 245 kPa before locking
    np.testing.assert_allclose(rows["g"][40], t.data["g"][2, 40], rtol=0.04)  # 200 kPa
