"""driver_node's joint_states as robot_state_publisher and MoveIt read them: the URDF's joint
names with the frame's prefix, in its limits, stamped like the inflation they come from, the
gripper joint scaled by `wrap_kpa` (applied at once), silent while inactive."""

from __future__ import annotations

import threading

import pytest
from helpers import wait_until
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from ros_helpers import hardware_of, overrides, ros_context, spinning
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Float64
from urdf_helpers import moving_joints, robot

from octogripper_ros.nodes.driver_node import DriverNode

pytestmark = pytest.mark.ros


def test_joint_states_follow_the_inflation_under_the_urdf_names() -> None:
    limits = moving_joints(robot(prefix="left/"))
    with ros_context() as context:
        driver = DriverNode(
            context=context, namespace="left", parameter_overrides=overrides(sim_scene="empty")
        )
        user = Node("user", context=context)
        lock = threading.Lock()
        joints: list[JointState] = []
        stamps: dict[tuple[int, int], float] = {}

        def stamp_of(m: JointState | FluidPressure) -> tuple[int, int]:
            return (m.header.stamp.sec, m.header.stamp.nanosec)

        def on_joints(m: JointState) -> None:
            with lock:
                joints.append(m)

        def on_pressure(m: FluidPressure) -> None:
            with lock:
                stamps[stamp_of(m)] = m.fluid_pressure

        user.create_subscription(JointState, "/left/joint_states", on_joints, 50)
        user.create_subscription(
            FluidPressure, "/left/inflation_pressure", on_pressure, qos_profile_sensor_data
        )
        setpoint = user.create_publisher(Float64, "/left/inflation_setpoint", 10)

        def last() -> JointState | None:
            with lock:
                return joints[-1] if joints else None

        try:
            with spinning(context, driver, user):
                assert hardware_of(driver).wait_connected(5.0)
                wait_until(last, 5.0, "joint_states")
                m = last()
                assert m is not None and list(m.name) == list(limits)
                assert m.header.frame_id == "left/octogripper"
                setpoint.publish(Float64(data=125_000.0))  # Pa gauge
                wait_until(lambda: (j := last()) and j.position[0] > 0.49, 5.0, "half wrapped")
                m = last()
                assert m is not None and m.position[0] < 0.51
                assert all(m.position[k] > 0.0 for k in range(1, len(m.name)))
                driver.set_parameters([Parameter("wrap_kpa", value=125.0)])  # live
                wait_until(lambda: (j := last()) and j.position[0] > 0.98, 5.0, "scaled")
                with lock:
                    seen = list(joints)
                    matched = [
                        j for j in seen if (j.header.stamp.sec, j.header.stamp.nanosec) in stamps
                    ]
                    rate = len(seen) / max(
                        1e-9,
                        (seen[-1].header.stamp.sec - seen[0].header.stamp.sec)
                        + (seen[-1].header.stamp.nanosec - seen[0].header.stamp.nanosec) * 1e-9,
                    )
                assert matched, "no joint_states stamp equals an inflation_pressure stamp"
                assert rate >= 10.0
                for j in seen:
                    for name, value in zip(j.name, j.position, strict=True):
                        assert limits[name][0] <= value <= limits[name][1], (name, value)
                driver.trigger_deactivate()
                with lock:
                    count = len(joints)
                # Silence has no event to wait for: half a second is 20+ messages if it spoke.
                threading.Event().wait(0.5)
                with lock:
                    assert len(joints) <= count + 1  # at most one already on its way
        finally:
            driver.close()
            for node in (driver, user):
                node.destroy_node()
