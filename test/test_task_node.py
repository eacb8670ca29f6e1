"""task_node + driver_node + simulated board, real rclpy: the grip task end to end."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import wait_until
from rclpy.node import Node
from ros_helpers import RIG_WATCHDOG_MS, overrides, ros_context, sim_boards
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger
from task_graph import assert_safe, fast_profile, graph, scene_file

from octogripper_ros.nodes.task_node import TaskNode
from octogripper_ros.settings import SettingsError

pytestmark = pytest.mark.ros
TASK_ORDER = ["attach", "lift", "wrap", "transport", "deliver", "release", "idle"]


def test_whole_sequence_on_the_sheet_in_order(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        response = g.trigger("start_task")
        assert response.success, response.message
        g.wait_phase("idle", 20.0)
        seen = g.phases[g.phases.index("attach") :]
        # A latched topic keeps only the newest phase, so a zero-length phase (deliver takes
        # 0 s in the sheet task) may be overtaken; everything seen is in order, nothing else.
        assert seen == [p for p in TASK_ORDER if p in seen], g.phases
        assert {"attach", "lift", "wrap", "transport", "release", "idle"} <= set(seen)
        assert g.board.max_inflation_seen_kpa == pytest.approx(250.0, abs=6.0)  # it did wrap
        finished = g.task.core.machine.last_finished
        assert finished is not None and finished.outcome == "delivered"
        assert_safe(g)
        assert g.board.world.vacuum.level_kpa == 0.0


def test_grip_answers_once_held_then_release(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        response = g.trigger("grip")
        assert response.success, response.message
        assert "held" in response.message
        assert g.phase() == "hold"
        assert g.board.world.contact.state == "sealed"
        refused = g.trigger("start_task")
        assert not refused.success and "refused" in refused.message
        assert g.phase() == "hold"  # the refusal changed nothing
        assert g.trigger("release").success
        g.wait_phase("idle")
        assert_safe(g)


def test_no_object_attach_times_out_and_ends_safe(tmp_path: Path) -> None:
    with graph("empty", fast_profile(tmp_path, attach_timeout_s=1.5)) as g:
        response = g.trigger("grip")
        assert not response.success
        assert "attach_timeout" in response.message
        assert g.phase() == "fault"
        assert_safe(g)
        wait_until(lambda: g.board.world.vacuum.level_kpa == 0.0, 3.0, "vacuum off")


def test_slip_in_transport_is_detected_and_ends_safe(tmp_path: Path) -> None:
    scene = scene_file(
        tmp_path, "slip", contact_delay_s=0.5, disturbance={"after_seal_s": 1.6, "load_n": 3.0}
    )
    with graph(scene, fast_profile(tmp_path, transport_s=3.0)) as g:
        assert g.trigger("start_task").success
        g.wait_phase("fault", 20.0)
        finished = g.task.core.machine.last_finished
        assert finished is not None and finished.reason == "object_lost"
        assert "transport" in g.phases
        assert g.board.world.contact.detached_at is not None  # the scene really let go
        assert_safe(g)


def test_link_cut_mid_task_aborts_safe_with_the_reason(tmp_path: Path) -> None:
    with graph(
        scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path, transport_s=5.0)
    ) as g:
        assert g.trigger("start_task").success
        g.wait_phase("transport", 15.0)
        sim_boards(g.driver)[0].cut_link()
        g.wait_phase("fault", 5.0)
        finished = g.task.core.machine.last_finished
        assert finished is not None and finished.reason == "link_lost"
        # The board, alone, vents on its watchdog.
        vented_by = RIG_WATCHDOG_MS / 1000.0 + 3.0  # the rig's watchdog, then the vent itself
        wait_until(lambda: g.board.world.inflation.pressure_kpa < 5.0, vented_by, "board vented")
        assert g.board.world.vacuum.level_kpa == 0.0


def test_calls_in_the_wrong_phase_are_refused_and_change_nothing(tmp_path: Path) -> None:
    # A lift long enough that the refused calls below all land inside it.
    profile = fast_profile(tmp_path, lift_s=5.0)
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), profile) as g:
        refused = g.trigger("release")
        assert not refused.success and "refused" in refused.message
        assert g.phase() == "idle"
        assert g.trigger("start_task").success
        g.wait_phase("lift", 10.0)
        for name in ("grip", "start_task"):
            response = g.trigger(name)
            assert not response.success and "busy" in response.message
        assert g.phase() == "lift"
        assert g.trigger("abort").success
        g.wait_phase("idle", 3.0)
        assert_safe(g)


def test_bad_profile_stops_the_node_naming_it(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("task:\n  wrap_kpa: lots\n")
    for profile, name in ((str(bad), "wrap_kpa"), ("no_such_profile", "profile")):
        with ros_context() as context, pytest.raises(SettingsError, match=name):
            TaskNode(context=context, parameter_overrides=overrides(profile=profile))


def test_two_button_teleop_bends_and_sucks_while_held(tmp_path: Path) -> None:
    with graph("empty", fast_profile(tmp_path)) as g:
        joy = g.user.create_publisher(Joy, "joy", 10)

        def press(bend: int, suction: int) -> None:
            joy.publish(Joy(buttons=[bend, suction]))

        press(1, 0)
        wait_until(lambda: g.board.inflation_setpoint_kpa > 200.0, 3.0, "bending")
        press(1, 1)
        wait_until(lambda: g.board.vacuum_setpoint_kpa < 0.0, 3.0, "suction")
        press(0, 0)
        wait_until(
            lambda: g.board.inflation_setpoint_kpa == 0.0 and g.board.vacuum_setpoint_kpa == 0.0,
            3.0,
            "released",
        )
        assert g.phase() == "idle"  # teleop never starts the task machine


@pytest.mark.parametrize("arm_succeeds", [True, False])
def test_lift_by_an_arm_service_waits_for_its_answer(tmp_path: Path, arm_succeeds: bool) -> None:
    calls: list[float] = []

    def lift(_request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        calls.append(1.0)
        response.success = arm_succeeds
        response.message = "lifted" if arm_succeeds else "joint limit"
        return response

    profile = fast_profile(tmp_path, lift_service="/arm/lift", lift_s=0.0)
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), profile) as g:
        arm = Node("arm", context=g.user.context)
        arm.create_service(Trigger, "/arm/lift", lift)
        g.executor_add([arm])
        wait_until(lambda: g.task.arm_clients["lift"].service_is_ready(), 5.0, "arm service")
        assert g.trigger("start_task").success
        g.wait_phase("wrap" if arm_succeeds else "fault", 10.0)
        assert calls == [1.0]
        if not arm_succeeds:
            finished = g.task.core.machine.last_finished
            assert finished is not None
            assert finished.reason == "arm_failed" and "joint limit" in finished.text


def test_wrap_pressure_is_picked_by_the_model_for_an_object_size(tmp_path: Path) -> None:
    with ros_context() as context:
        big = TaskNode(context=context, parameter_overrides=overrides(object_radius_mm=260.0))
        small = TaskNode(
            "small", context=context, parameter_overrides=overrides(object_radius_mm=40.0)
        )
        try:
            # A smaller object needs a tighter curl: more pressure; both inside the envelope.
            assert 50.0 < big.task_config.wrap_kpa < small.task_config.wrap_kpa <= 300.0
        finally:
            big.destroy_node()
            small.destroy_node()
        with pytest.raises(SettingsError, match="object_radius_mm"):
            TaskNode(context=context, parameter_overrides=overrides(object_radius_mm=1.0))
