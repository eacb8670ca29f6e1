"""control_msgs/GripperCommand as the stack uses it has upstream's type hashes.

Real clients (MoveIt, a ros2_control GripperActionController client, BehaviorTree.ROS2) match an
action server by type name and RIHS01 type hash. In the venv, control_msgs is built from
venv_interfaces/control_msgs; on a ROS install it is the distribution's. Either way, every hash
generated for it must equal the hash of control_msgs' definition, computed here independently
(test/rihs01.py), after that hasher is shown to reproduce hashes built by upstream's toolchain.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from types import ModuleType

import pytest
from helpers import wait_until
from rihs01 import Registry

ROOT = Path(__file__).resolve().parents[1]

# control_msgs (ros-controls/control_msgs), msg/GripperCommand.msg and action/GripperCommand.action
GRIPPER_COMMAND = [("position", "float64"), ("max_effort", "float64")]
GRIPPER_STATE = [
    ("position", "float64"),
    ("effort", "float64"),
    ("stalled", "bool"),
    ("reached_goal", "bool"),
]


def upstream_control_msgs() -> Registry:
    registry = Registry()
    registry.message("control_msgs/msg/GripperCommand", GRIPPER_COMMAND)
    registry.action(
        "control_msgs/action/GripperCommand",
        [("command", "control_msgs/msg/GripperCommand")],
        GRIPPER_STATE,
        GRIPPER_STATE,
    )
    return registry


def share_of(module: ModuleType) -> Path:
    """<prefix>/share/<package> of an imported interface package (venv or ROS install)."""
    assert module.__file__ is not None
    package = Path(module.__file__).resolve().parent  # <prefix>/lib/pythonX.Y/site-packages/<pkg>
    return package.parents[3] / "share" / package.name


def generated_hashes(module: ModuleType, relative: str) -> dict[str, str]:
    data = json.loads((share_of(module) / relative).read_text())
    return {entry["type_name"]: entry["hash_string"] for entry in data["type_hashes"]}


def test_the_hasher_reproduces_hashes_built_upstream() -> None:
    import std_srvs
    import test_msgs

    registry = Registry()
    registry.service("std_srvs/srv/Trigger", [], [("success", "bool"), ("message", "string")])
    registry.action(
        "test_msgs/action/Fibonacci",
        [("order", "int32")],
        [("sequence", "int32[]")],
        [("sequence", "int32[]")],
    )
    trigger = generated_hashes(std_srvs, "srv/Trigger.json")
    fibonacci = generated_hashes(test_msgs, "action/Fibonacci.json")
    # A service and an action with everything they reference (Time, UUID, ServiceEventInfo).
    assert (len(trigger), len(fibonacci)) == (6, 16)
    expected = trigger | fibonacci
    assert {name: registry.type_hash(name) for name in expected} == expected
    # A widely published anchor: std_msgs/msg/String on any kilted install.
    registry.message("std_msgs/msg/String", [("data", "string")])
    assert registry.type_hash("std_msgs/msg/String") == (
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
    )


def test_every_generated_gripper_command_hash_is_upstreams() -> None:
    import control_msgs

    registry = upstream_control_msgs()
    generated = generated_hashes(control_msgs, "action/GripperCommand.json")
    generated |= generated_hashes(control_msgs, "msg/GripperCommand.json")
    assert "control_msgs/action/GripperCommand" in generated
    assert len(generated) == 17
    assert {name: registry.type_hash(name) for name in generated} == generated


def test_a_changed_field_changes_the_hash() -> None:
    # The comparison above can fail: one renamed field gives another hash.
    registry = upstream_control_msgs()
    before = registry.type_hash("control_msgs/action/GripperCommand")
    registry.message(
        "control_msgs/msg/GripperCommand", [("position", "float64"), ("effort", "float64")]
    )
    assert registry.type_hash("control_msgs/action/GripperCommand") != before


@pytest.mark.ros
def test_the_action_server_announces_upstreams_type_and_hash() -> None:
    from control_msgs.action import GripperCommand
    from rclpy.action import ActionServer
    from ros_helpers import ros_context

    with ros_context() as context:
        import rclpy

        node = rclpy.create_node("hash_probe", context=context)
        try:
            # A name of its own: servers of earlier tests may linger in discovery for a while.
            action = f"hash_probe_{os.getpid()}/gripper_cmd"
            server = ActionServer(node, GripperCommand, action, lambda _goal: None)
            topic = f"/{action}/_action/feedback"
            wait_until(lambda: node.get_publishers_info_by_topic(topic), 5.0, "feedback topic")
            (info,) = node.get_publishers_info_by_topic(topic)
            name = "control_msgs/action/GripperCommand_FeedbackMessage"
            assert info.topic_type == name
            assert str(info.topic_type_hash) == upstream_control_msgs().type_hash(name)
            server.destroy()
        finally:
            node.destroy_node()


def test_the_venv_interface_package_stays_out_of_a_ros_install() -> None:
    # colcon on a ROS workspace finds only the ament_python package, never the venv's control_msgs.
    colcon = Path(sys.executable).with_name("colcon")
    if not colcon.exists():  # a ROS install: the distribution's colcon
        colcon = Path(shutil.which("colcon") or "colcon")
    result = subprocess.run(
        [str(colcon), "--log-base", "/dev/null", "list", "--base-paths", str(ROOT)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    assert [line.split()[0] for line in result.stdout.splitlines()] == ["octogripper_ros"]
    assert (ROOT / "venv_interfaces" / "control_msgs" / "COLCON_IGNORE").is_file()
    # ... and rosdep brings the real one there.
    exec_depends = {e.text for e in ET.parse(ROOT / "package.xml").getroot().iter("exec_depend")}
    assert "control_msgs" in exec_depends
