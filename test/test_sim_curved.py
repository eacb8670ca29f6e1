"""Bend-model scenes: a curved object whose sucker contact follows the arm's bend shape."""

import math
from itertools import pairwise
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_sim_board import Host

from octogripper_ros.sim.board import SimBoard
from octogripper_ros.sim.contact_geometry import touch_table
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.pneumatics import VacuumParams
from octogripper_ros.sim.scene import (
    CURVED_PULL_OFF_N,
    ContactState,
    SceneContact,
    SceneError,
    load_scene,
    scene_from_dict,
)
from octogripper_ros.sim.world import SensorParams, SimWorld

CURVED = 1.0 / 260.0
OPEN, SEALED = VacuumParams().open_level_kpa, VacuumParams().sealed_level_kpa


def _bend_scene(**obj: object) -> dict:
    return {"name": "c", "model": "bend", "object": {"curvature_per_mm": CURVED, **obj}}


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"model": "finite_element", "object": {}}, "'model'"),
        ({"model": "bend", "object": {}}, "'object.curvature_per_mm'"),
        ({"model": "bend", "object": None}, "'model: bend'"),
        (_bend_scene(curvature_per_mm=-0.01), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=0.0), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=1.0), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm="1/260"), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=True), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=math.nan), "'object.curvature_per_mm'"),
        ({"object": {"curvature_per_mm": CURVED}}, "'object.curvature_per_mm'"),
        ({"model": "lumped", "object": {"curvature_per_mm": CURVED}}, "'model: bend'"),
    ],
)
def test_bad_bend_schema_is_refused_naming_file_and_field(data: dict, field: str) -> None:
    with pytest.raises(SceneError, match=r"^bad\.yaml: ") as err:
        scene_from_dict(data, "bad.yaml")
    assert field in str(err.value)


def test_bad_bend_scene_file_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "wobbly.yaml"
    path.write_text("model: bend\nobject:\n  weight_n: 0.1\n")
    with pytest.raises(SceneError, match=r"wobbly\.yaml: 'model: bend' needs 'object\."):
        load_scene(str(path))


@pytest.mark.parametrize("name", ["empty", "sheet", "slip"])
def test_lumped_scenes_are_unchanged_and_ignore_the_inflation(name: str) -> None:
    scene = load_scene(name)
    assert scene.model == "lumped" and scene.curvature_per_mm == 0.0
    runs = []
    for inflation in (0.0, 250.0):
        contact = SceneContact(scene, 4.5)
        assert contact.touch is None  # no shape computed for a lumped scene
        runs.append(
            [contact.update(i * 0.01, True, -80.0, inflation) for i in range(800)] + [contact.state]
        )
    assert runs[0] == runs[1]
    if scene.object_present:
        assert max(runs[0][:-1]) == 1.0  # all suckers seal, as before


def test_curved_scene_touching_count_rises_to_an_optimum_then_falls() -> None:
    scene = load_scene("curved")
    assert scene.model == "bend" and scene.curvature_per_mm == pytest.approx(CURVED)
    for alpha, lo, hi in ((4.5, 110.0, 160.0), (9.0, 120.0, 190.0)):
        table = touch_table(alpha, scene.curvature_per_mm)
        best_p, best = table.peak()
        print(f"alpha {alpha}: peak {best}/{table.connected} suckers at {best_p:.0f} kPa")
        counts, pressures = table.counts, table.pressures_kpa
        i = pressures.index(best_p)
        assert lo <= best_p <= hi  # published best: 130 kPa (4.5 deg), 170 kPa (9 deg)
        assert 0 < counts[0] < best <= table.connected  # a straight arm touches only a part
        # Rising (never falling) up to the optimum, then well below it once curled tighter.
        assert all(a <= b for a, b in pairwise(counts[: i + 1]))
        assert max(counts[i + 30 :]) < best / 2
        contact = SceneContact(scene, alpha)
        # Calibrated: the published best pull-off at -80 kPa, at the model's best pressure.
        assert contact.pull_off_n(-80.0, best_p) == pytest.approx(CURVED_PULL_OFF_N[alpha])
        assert contact.pull_off_n(-80.0, 0.0) < contact.pull_off_n(-80.0, best_p)


@given(
    st.floats(-10.0, 400.0, allow_nan=False),
    st.floats(-90.0, 0.0, allow_nan=False),
)
@settings(max_examples=200, deadline=None)
def test_any_pressure_gives_a_finite_count_and_fraction(inflation: float, vacuum: float) -> None:
    contact = SceneContact(load_scene("curved"), 4.5)
    assert 0 <= contact.touch.count_at(inflation) <= contact.touch.connected
    fractions = [contact.update(t * 0.01, True, vacuum, inflation) for t in range(260)]
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert math.isfinite(contact.pull_off_n(vacuum, inflation))


def _curved_host(alpha_name: str = "alpha_4_5") -> Host:
    world = SimWorld(
        gripper_params(alpha_name),
        load_scene("curved"),
        inflation_sensor=SensorParams(noise_kpa=0.0),
        vacuum_sensor=SensorParams(noise_kpa=0.0),
    )
    return Host(SimBoard(world))


def _level(count: int, connected: int) -> float:
    return OPEN + (SEALED - OPEN) * count / connected


def test_board_on_the_curved_scene_seals_at_the_optimum_and_partly_when_straight() -> None:
    table = touch_table(4.5, load_scene("curved").curvature_per_mm)
    best_p, best = table.peak()
    levels, counts = {}, {}
    for inflation in (best_p, 0.0):
        host = _curved_host()
        host.send("INF", f"{inflation:.1f}")
        host.send("VAC", "-80.0")
        host.run(3.0)  # the object is reached 2 s after the vacuum comes on
        tel = host.telemetry[-1]
        count = host.board.world.contact.touch.count_at(host.board.world.inflation.pressure_kpa)
        assert host.board.world.contact.state is ContactState.SEALED
        assert tel.vacuum_kpa == pytest.approx(_level(count, table.connected), abs=0.5)
        assert all(
            math.isfinite(t.vacuum_kpa) and math.isfinite(t.inflation_kpa) for t in host.telemetry
        )
        levels[inflation], counts[inflation] = tel.vacuum_kpa, count
    # At the optimum the line reaches (nearly) the sealed level: only the suckers that miss
    # the object still leak (the regulator may sit a fraction of a kPa off the table's peak).
    assert counts[best_p] >= best - 1
    assert levels[best_p] < SEALED + 4.0
    # Straight arm on a curved object: a part of the suckers touch, between open and sealed.
    assert OPEN - 3.0 > levels[0.0] > levels[best_p] + 3.0


def test_curling_past_the_object_peels_the_suckers_off() -> None:
    host = _curved_host()
    best_p, _ = touch_table(4.5, CURVED).peak()
    host.send("INF", f"{best_p:.1f}")
    host.send("VAC", "-80.0")
    host.run(3.0)
    held = host.telemetry[-1].vacuum_kpa
    host.send("INF", "250.0")  # the sheet task's wrap: far tighter than a 260 mm object
    host.run(1.0)
    assert host.board.world.contact.state is ContactState.DETACHED
    assert host.telemetry[-1].vacuum_kpa > held + 10.0
    assert all(math.isfinite(t.vacuum_kpa) for t in host.telemetry)
