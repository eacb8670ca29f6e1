"""The task node learns of link loss and board faults from the driver's driver_state topic,
whatever the driver's node is called (it used to match /diagnostics names by that name)."""

from __future__ import annotations

from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from helpers import wait_until
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from ros_helpers import RIG_LINK, call, hardware_of, overrides, ros_context, sim_boards, spinning
from std_msgs.msg import String
from std_srvs.srv import Trigger
from task_graph import fast_profile, scene_file

from octogripper_ros.link import LinkState
from octogripper_ros.link import wire as p
from octogripper_ros.nodes import driver_state
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("trouble", ["link_cut", "board_fault"])
def test_a_renamed_driver_still_has_its_faults_handled(tmp_path: Path, trouble: str) -> None:
    scene = scene_file(tmp_path, "sheet", contact_delay_s=0.5)
    with ros_context() as context:
        driver = DriverNode(
            "left_gripper_hw",  # not the name the task node was ever told
            context=context,
            parameter_overrides=overrides(sim_scene=scene, reconnect_period_s=0.1, **RIG_LINK),
        )
        # Pressures going quiet would also end the task, after 10 s: this must be quicker.
        task = TaskNode(
            context=context,
            parameter_overrides=overrides(
                profile=fast_profile(tmp_path, transport_s=8.0), link_timeout_s=10.0
            ),
        )
        user = Node("user", context=context)
        phases: list[str] = []
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        user.create_subscription(String, "task_phase", lambda m: phases.append(m.data), latched)
        states: list[DiagnosticStatus] = []
        user.create_subscription(
            DiagnosticStatus, driver_state.TOPIC, states.append, driver_state.QOS
        )
        try:
            with spinning(context, driver, task, user):
                assert hardware_of(driver).wait_connected(5.0)
                wait_until(lambda: not task.not_ready(), 5.0, "the task ready")
                wait_until(lambda: bool(states), 5.0, "the driver's state")
                assert driver_state.read(states[-1]).state.link is LinkState.CONNECTED
                assert call(user, Trigger, "start_task", Trigger.Request()).success
                wait_until(lambda: phases[-1:] == ["transport"], 15.0, "transport")
                board = sim_boards(driver)[0]
                if trouble == "link_cut":
                    board.cut_link()
                else:
                    board.board.faults |= p.Fault.OVERPRESSURE  # as its telemetry reports
                wait_until(lambda: phases[-1:] == ["fault"], 5.0, "the task's fault")
                finished = task.core.machine.last_finished
                assert finished is not None
                expected = "link_lost" if trouble == "link_cut" else "driver_fault"
                assert finished.reason == expected and "driver reports" in finished.text
                last = driver_state.read(states[-1]).state
                assert last.link is not LinkState.CONNECTED or last.faults == p.Fault.OVERPRESSURE
        finally:
            driver.close()
            for node in (driver, task, user):
                node.destroy_node()
