"""Level 1 (beam) and level 2 (finite-strain section FE): physics, convergence, failure edges."""

import math

import numpy as np
import pytest

from octogripper_ros.model import beam
from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.material import Material
from octogripper_ros.model.mesh import build_mesh, mesh_area
from octogripper_ros.model.section_assembly import SectionModel
from octogripper_ros.model.section_fe import solve_section

H = 0.3  # coarse mesh keeps the suite fast; convergence is tested below


@pytest.fixture(scope="module")
def k2_curve():
    return solve_section([0.0, 20.0, 100.0, 150.0, 200.0, 250.0], K=2.0, h=H)


def test_mesh_area_converges_to_the_section_area() -> None:
    exact = math.pi / 2 - 0.5 * math.radians(60) * (0.25 - 0.1)  # half disk minus half chamber
    errs = [abs(mesh_area(build_mesh(h, math.sqrt(0.1), 0.5, 120.0)) - exact) for h in (0.2, 0.1)]
    assert errs[1] < errs[0] < 0.02


def test_exact_hessian_matches_finite_differences() -> None:
    m = SectionModel(2.0, Material(), h=H)
    rng = np.random.default_rng(1)
    u = m.initial_state() + 0.003 * rng.standard_normal(m.ndof)
    u[-1] = 0.1
    _, g, Hm = m.assemble(u, 0.7)
    eps = 1e-6
    for i in [*rng.choice(m.ndof - 2, 5, replace=False).tolist(), m.ndof - 2, m.ndof - 1]:
        e = np.zeros(m.ndof)
        e[i] = eps
        assert g[i] == pytest.approx(
            (m.energy(u + e, 0.7) - m.energy(u - e, 0.7)) / (2 * eps), rel=1e-5, abs=1e-7
        )
        hn = (m.assemble(u + e, 0.7)[1] - m.assemble(u - e, 0.7)[1]) / (2 * eps)
        np.testing.assert_allclose(Hm[i].toarray().ravel(), hn, rtol=1e-4, atol=1e-4)


def test_unloaded_section_has_the_small_strain_bending_stiffness(k2_curve) -> None:
    ei = 3.0 * beam.section_properties(2.0)["inertia"]  # E I / (mu R_o^4), E = 3 mu
    assert k2_curve.bending_stiffness[0] == pytest.approx(ei, rel=0.03)
    assert k2_curve.g[0] == 0.0 and k2_curve.cavity_volume_ratio[0] == pytest.approx(1.0)


def test_beam_is_several_fold_too_small_at_200kpa(k2_curve) -> None:
    g_beam = beam.beam_section([200.0], Design(3.0)).g[0]
    assert k2_curve.g[4] > 4.0 * g_beam
    # and wrong in shape: at low pressure the finite-strain bending is far below linear
    assert k2_curve.g[1] < 0.5 * beam.beam_section([20.0], Design(3.0)).g[0]


def test_chamber_balloons_roughly_tenfold_by_200kpa(k2_curve) -> None:
    assert 8.0 < k2_curve.cavity_volume_ratio[4] < 25.0
    assert np.all(np.diff(k2_curve.cavity_volume_ratio) > 0)


def test_curvature_rises_with_pressure_and_with_K(k2_curve) -> None:
    assert np.all(np.diff(k2_curve.g) > 0)
    g = [solve_section([150.0], K=k, h=H).g[0] for k in (1.75, 2.0, 2.5)]
    assert g[0] < g[1] < g[2]


def test_mesh_convergence_on_a_coarse_mesh() -> None:
    g = [solve_section([200.0], h=h).g[0] for h in (0.3, 0.2, 0.15)]
    assert abs(g[0] - g[2]) / g[2] < 0.03
    assert abs(g[1] - g[2]) / g[2] < 0.02


def test_neo_hookean_beyond_its_limit_point_raises_naming_the_pressure() -> None:
    nh = Material(jm=None)
    assert solve_section([100.0], material=nh, h=H).g[0] > 0  # fine below the limit point
    with pytest.raises(ConvergenceError) as err:
        solve_section([200.0], material=nh, h=H)
    assert err.value.parameter == "pressure_kpa" and err.value.value == 200.0
    assert "limit point" in str(err.value)
    last = float(str(err.value).split("past ")[1].split(" kPa")[0])
    assert 120.0 < last < 180.0  # P/mu ~ 0.8, well before 200 kPa


def test_gent_beyond_locking_raises() -> None:
    with pytest.raises(ConvergenceError, match="locking") as err:
        solve_section([400.0], h=H)
    assert err.value.parameter == "pressure_kpa" and err.value.value == 400.0


def test_direct_solve_fails_where_continuation_succeeds(k2_curve) -> None:
    with pytest.raises(ConvergenceError, match="continuation"):
        solve_section([200.0], h=H, direct=True)
    assert np.isfinite(k2_curve.g[4])


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"K": 1.0}, "K"), ({"K": 1.55}, "K"), ({"h": 0.001}, "mesh_h"), ({"h": 2.0}, "mesh_h")],
)
def test_bad_section_inputs_raise_naming_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(ModelError) as err:
        solve_section([100.0], **{"h": H, **kwargs})
    assert err.value.parameter == name


@pytest.mark.parametrize("bad", [[-10.0], [float("nan")], [200.0, 100.0]])
def test_bad_pressures_raise(bad: list) -> None:
    with pytest.raises(ModelError) as err:
        solve_section(bad, h=H)
    assert err.value.parameter == "pressure_kpa"
