"""Two grippers side by side (namespaces, two simulated boards): a fault on one never
touches the other."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import wait_until
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from ros_helpers import RIG_LINK, call, hardware_of, overrides, ros_context, sim_boards, spinning
from std_msgs.msg import String
from std_srvs.srv import Trigger
from task_graph import fast_profile, scene_file

from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.task_node import TaskNode

pytestmark = pytest.mark.ros


def test_link_cut_on_the_right_leaves_the_left_task_to_finish(tmp_path: Path) -> None:
    scene = scene_file(tmp_path, "sheet", contact_delay_s=0.5)
    profile = fast_profile(tmp_path, transport_s=2.5)
    with ros_context() as context:
        nodes = {}
        for side in ("left", "right"):
            nodes[side] = (
                DriverNode(
                    context=context,
                    namespace=side,
                    parameter_overrides=overrides(
                        sim_scene=scene, reconnect_period_s=0.1, **RIG_LINK
                    ),
                ),
                TaskNode(
                    context=context, namespace=side, parameter_overrides=overrides(profile=profile)
                ),
            )
        user = Node("user", context=context)
        phases: dict[str, list[str]] = {"left": [], "right": []}
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for side in phases:
            user.create_subscription(
                String,
                f"/{side}/task_phase",
                lambda m, side=side: phases[side].append(m.data),
                latched,
            )
        all_nodes = [n for pair in nodes.values() for n in pair] + [user]
        try:
            with spinning(context, *all_nodes):
                for driver, task in nodes.values():
                    assert hardware_of(driver).wait_connected(5.0)
                    wait_until(lambda task=task: not task.not_ready(), 5.0, "task ready")
                for side in phases:
                    response = call(user, Trigger, f"/{side}/start_task", Trigger.Request())
                    assert response.success, response.message
                wait_until(lambda: phases["right"][-1:] == ["transport"], 15.0, "right transport")
                sim_boards(nodes["right"][0])[0].cut_link()
                wait_until(lambda: phases["right"][-1:] == ["fault"], 5.0, "right fault")
                finished = nodes["right"][1].core.machine.last_finished
                assert finished is not None and finished.reason == "link_lost"
                wait_until(
                    lambda: phases["left"][-1:] == ["idle"] and "transport" in phases["left"],
                    15.0,
                    "left delivered",
                )
                finished = nodes["left"][1].core.machine.last_finished
                assert finished is not None and finished.outcome == "delivered"
                assert hardware_of(nodes["left"][0]).connected
        finally:
            for driver, _task in nodes.values():
                driver.close()
            for node in all_nodes:
                node.destroy_node()
