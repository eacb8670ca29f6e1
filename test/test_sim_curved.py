"""Curved-object scenes: sucker contact from the level-4 rod with suckers; level selection."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import known
from hypothesis import given, settings
from hypothesis import strategies as st
from test_sim_board import Host

from octogripper_ros.model import levels
from octogripper_ros.sim.board import SimBoard
from octogripper_ros.sim.contact_geometry import rigid_touch_table, touch_table
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.pneumatics import VacuumParams
from octogripper_ros.sim.scene import (
    SceneContact,
    SceneContactState,
    SceneError,
    flat_pull_off_n,
    load_scene,
    scene_from_dict,
)
from octogripper_ros.sim.world import SensorParams, SimWorld

CURVED = 1.0 / 260.0
OPEN, SEALED = VacuumParams().open_level_kpa, VacuumParams().sealed_level_kpa


def _bend_scene(**obj: object) -> dict:
    return {
        "name": "c",
        "needs": ["sucker_contact_count"],
        "object": {"curvature_per_mm": CURVED, **obj},
    }


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"model": "bend", "object": {}}, "'model' is replaced by 'needs'"),
        ({"needs": "sucker_contact_count", "object": {}}, "'needs'"),
        ({"needs": ["finite_element"], "object": {}}, "'needs'"),
        ({"needs": ["sucker_contact_count"], "object": {}}, "'object.curvature_per_mm'"),
        ({"needs": ["wrap_pressure"], "object": {}}, "'object.curvature_per_mm'"),
        ({"needs": ["sucker_contact_count"], "object": None}, "need an 'object'"),
        (_bend_scene(curvature_per_mm=-0.01), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=0.0), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=1.0), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=1e-6), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm="1/260"), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=True), "'object.curvature_per_mm'"),
        (_bend_scene(curvature_per_mm=math.nan), "'object.curvature_per_mm'"),
        ({"object": {"curvature_per_mm": CURVED}}, "'object.curvature_per_mm'"),
        ({"needs": ["tip_force"], "object": {}}, "'object.surface_distance_mm'"),
        ({"object": {"surface_distance_mm": 30.0}}, "'object.surface_distance_mm'"),
        ({"needs": ["tip_force"], "object": {"surface_distance_mm": -1}}, "surface_distance"),
    ],
)
def test_bad_needs_schema_is_refused_naming_file_and_field(data: dict, field: str) -> None:
    with pytest.raises(SceneError, match=r"^bad\.yaml: ") as err:
        scene_from_dict(data, "bad.yaml")
    assert field in str(err.value)


def test_bad_needs_scene_file_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "wobbly.yaml"
    path.write_text("needs: [sucker_contact_count]\nobject:\n  weight_n: 0.1\n")
    with pytest.raises(SceneError, match=r"wobbly\.yaml: the needs .* need 'object\."):
        load_scene(str(path))


@pytest.mark.parametrize("name", ["empty", "sheet", "slip"])
def test_lumped_scenes_are_unchanged_and_ignore_the_inflation(name: str) -> None:
    scene = load_scene(name)
    assert scene.needs == ("gas_volume",) and scene.curvature_per_mm == 0.0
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


PUBLISHED_BEST_KPA = {4.5: 130.0, 9.0: 170.0}


def test_curved_scene_count_rises_to_every_sucker_at_the_published_best_pressure() -> None:
    scene = load_scene("curved")
    assert scene.counts_suckers and scene.curvature_per_mm == pytest.approx(CURVED)
    for alpha in (4.5, 9.0):
        table = touch_table(alpha, scene.curvature_per_mm)
        best_p, best = table.peak()
        print(f"alpha {alpha}: {best}/{table.connected} suckers from {best_p} kPa")
        counts, pressures = np.array(table.counts), np.array(table.pressures_kpa)
        assert table.level == 4 and best == table.connected
        # the paper's best pressures, tested in 10 kPa steps: held to half a step
        assert best_p == pytest.approx(PUBLISHED_BEST_KPA[alpha], abs=5.0)
        assert 0 < counts[0] < best  # a straight arm touches only a part
        assert np.all(counts[pressures >= best_p] >= best - 1)  # tighter: it hugs the object
        contact = SceneContact(scene, alpha)
        # every sucker engaged: the arm's whole predicted pull-off at -80 kPa
        assert contact.pull_off_n(-80.0, best_p) == pytest.approx(flat_pull_off_n(alpha))
        assert contact.pull_off_n(-80.0, 0.0) < contact.pull_off_n(-80.0, best_p)
        # the cheaper rigid level-3 estimate sits elsewhere (what the rule weighs: its best
        # pressure is off by more than the tolerance)
        rigid = rigid_touch_table(alpha, scene.curvature_per_mm)
        assert abs(rigid.best_kpa - best_p) > levels.CARDS["sucker_contact_count"].tolerance


def test_the_rule_picks_the_cheapest_level_within_tolerance() -> None:
    cands = (
        levels.Candidate(4, "c", "reference", 0.0, 1.0),
        levels.Candidate(1, "a", "cheapest", 9.0, 1e-6),
        levels.Candidate(3, "b", "middle", 2.0, 1e-4),
    )  # listed in any order: the rule sorts by cost

    def pick(tol: float) -> levels.Choice:
        return levels.choose(levels.Need("x", "quantity", "%", tol, "ref", cands))

    assert pick(2.0).chosen is cands[2] and pick(2.0).passed_over == (cands[1],)  # 2.0 <= 2.0
    assert pick(1.9).chosen is cands[0] and pick(1.9).passed_over == cands[1:]
    assert pick(9.0).chosen is cands[1] and pick(9.0).passed_over == ()
    for card in levels.CARDS.values():  # every card has its reference, so always an answer
        assert any(c.error == 0.0 for c in card.candidates)
        assert levels.choose(card).chosen.error <= card.tolerance


def test_the_curved_scene_says_which_level_answers_what() -> None:
    contact = SceneContact(load_scene("curved"), 9.0)
    text = contact.describe()
    lines = text.splitlines()
    assert len(lines) == 4  # gas volume, contact count, wrap pressure, the hold
    assert lines[0].startswith("chamber gas volume: level 3") and "per evaluation" in lines[0]
    for line, card in zip(
        lines[:3], ("gas_volume", "sucker_contact_count", "wrap_pressure"), strict=True
    ):
        for passed in levels.choose(levels.CARDS[card]).passed_over:
            assert f"not level {passed.level} ({passed.method})" in line
    assert lines[1].startswith("best pressure of the touching count: level 4")
    assert "14 of 14 suckers engaged from" in lines[1]
    assert "not level 3" in lines[1] and "computed at start-up in" in lines[1]
    assert lines[2].startswith("wrap pressure for the object: level 4")
    assert f"{contact.models.wrap_kpa:.1f} kPa" in lines[2]
    # the task's pressure is the board's best
    assert known(contact.models.wrap_kpa) == known(contact.touch).best_kpa
    assert lines[3].startswith("sucker hold: level 4 pull-off, predicted")
    assert f"{flat_pull_off_n(9.0):.2f} N" in lines[3]
    lumped = SceneContact(load_scene("sheet"), 4.5)
    assert lumped.describe().splitlines()[0].startswith("chamber gas volume: level 3")
    assert len(lumped.describe().splitlines()) == 2
    assert "all connected suckers sealed" in lumped.describe()


def test_a_tip_force_scene_answers_from_level_4() -> None:
    data = {"needs": ["tip_force"], "object": {"surface_distance_mm": 30.0}}
    contact = SceneContact(scene_from_dict(data, "force.yaml"), 9.0)
    assert "tip force on a flat surface: level 4" in contact.describe()
    f = [contact.models.tip_force_n(p) for p in (0.0, 150.0, 200.0)]
    assert f[0] == 0.0 < f[1] < f[2]


@given(
    st.floats(-10.0, 400.0, allow_nan=False),
    st.floats(-90.0, 0.0, allow_nan=False),
)
@settings(max_examples=200, deadline=None)
def test_any_pressure_gives_a_finite_count_and_fraction(inflation: float, vacuum: float) -> None:
    contact = SceneContact(load_scene("curved"), 4.5)
    touch = known(contact.touch)
    assert 0 <= touch.count_at(inflation) <= touch.connected
    fractions = [contact.update(t * 0.01, True, vacuum, inflation) for t in range(260)]
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert math.isfinite(contact.pull_off_n(vacuum, inflation))


def _curved_host(alpha_name: str = "alpha_4_5", weight_n: float | None = None) -> Host:
    scene = load_scene("curved")
    world = SimWorld(
        gripper_params(alpha_name),
        scene if weight_n is None else replace(scene, weight_n=weight_n),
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
        # light enough for the few base suckers a straight arm lays on the object to hold it
        host = _curved_host(weight_n=0.1)
        host.send("INF", f"{inflation:.1f}")
        host.send("VAC", "-80.0")
        host.run(3.0)  # the object is reached 2 s after the vacuum comes on
        count = known(host.board.world.contact.touch).count_at(
            host.board.world.inflation.pressure_kpa
        )
        assert host.board.world.contact.state is SceneContactState.SEALED
        assert host.vacuum_kpa == pytest.approx(_level(count, table.connected), abs=0.5)
        assert all(
            t.vacuum_kpa is not None
            and t.inflation_kpa is not None
            and math.isfinite(t.vacuum_kpa)
            and math.isfinite(t.inflation_kpa)
            for t in host.telemetry
        )
        levels[inflation], counts[inflation] = host.vacuum_kpa, count
    # At the optimum every connected sucker is on the object: the line reaches the sealed level
    assert counts[best_p] == best
    assert levels[best_p] <= _level(best, table.connected) + 0.5
    # Straight arm on a curved object: its base suckers only, well above the sealed level.
    assert counts[0.0] == table.counts[0] < best
    assert OPEN - 1.0 > levels[0.0] > levels[best_p] + 10.0


def test_a_straight_arm_drops_the_shipped_object_the_curled_one_holds_it() -> None:
    scene = load_scene("curved")
    contact = SceneContact(scene, 4.5)
    best_p, _ = known(contact.touch).peak()
    # the shipped object is heavier than the few base suckers of a straight arm hold
    assert contact.pull_off_n(-80.0, 0.0) < scene.weight_n < contact.pull_off_n(-80.0, best_p)
    host = _curved_host()
    host.send("VAC", "-80.0")
    host.run(3.5)
    assert host.board.world.contact.state is SceneContactState.DETACHED
    host = _curved_host()
    host.send("INF", f"{best_p:.1f}")
    host.send("VAC", "-80.0")
    host.run(3.5)
    assert host.board.world.contact.state is SceneContactState.SEALED


def test_curling_tighter_than_the_object_keeps_it() -> None:
    host = _curved_host()
    best_p, _ = touch_table(4.5, CURVED).peak()
    host.send("INF", f"{best_p:.1f}")
    host.send("VAC", "-80.0")
    host.run(3.0)
    held = host.vacuum_kpa
    host.send("INF", "250.0")  # the sheet task's wrap: far tighter than a 260 mm object
    host.run(1.0)
    # the arm cannot curl through the object: it hugs it, its suckers stay on
    assert host.board.world.contact.state is SceneContactState.SEALED
    assert host.vacuum_kpa == pytest.approx(held, abs=1.0)
    assert all(t.vacuum_kpa is not None and math.isfinite(t.vacuum_kpa) for t in host.telemetry)
