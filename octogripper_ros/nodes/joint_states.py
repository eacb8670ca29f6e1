"""driver_node's joint_states: the arm's joints for robot_state_publisher, RViz and MoveIt.

  joint_states  sensor_msgs/JointState (lifecycle: made at configure, published while active),
                with each inflation sample (at most MAX_RATE_HZ), stamped and framed exactly as
                that sample's inflation_pressure message: octogripper_joint (the gripper
                action's position, measured inflation / `wrap_kpa`, 0..1) and the bend joints
                of urdf/octogripper.urdf.xacro from the model (octogripper_ros/description.py).

Joint names carry the URDF prefix of the frame_id ('left/octogripper' -> 'left/...').
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from rclpy.lifecycle import LifecycleNode
from sensor_msgs.msg import JointState

from ..description import BendTable, joint_names, prefix_of, wrap_fraction
from ..model.geometry import Design

MAX_RATE_HZ = 50.0  # robot_state_publisher turns each message into TF: no use in more


@lru_cache(maxsize=8)
def names_for(frame_id: str) -> tuple[str, ...]:
    """The URDF's joint names under the prefix of `frame_id` (made once per frame)."""
    return tuple(joint_names(prefix_of(frame_id)))


class JointStates:
    def __init__(self, node: LifecycleNode) -> None:
        self.node = node
        self._pub: Any = None
        self._table: BendTable | None = None
        self._last_ns = -1

    def open(self, design: Design) -> None:
        """At configure: the publisher and the arm's bend table (~0.5 s, once per design)."""
        if self._table is None or self._table.design != design:
            self._table = BendTable(design)
        self._pub = self.node.create_lifecycle_publisher(JointState, "joint_states", 10)
        self._last_ns = -1

    def close(self) -> None:
        if self._pub is not None:
            self.node.destroy_lifecycle_publisher(self._pub)
        self._pub = None

    def publish(self, inflation_kpa: float, header: Any, wrap_kpa: float) -> None:
        """From an I/O thread, with the header of the inflation_pressure message just sent."""
        pub, table = self._pub, self._table
        stamp_ns = header.stamp.sec * 1_000_000_000 + header.stamp.nanosec
        if pub is None or table is None or 0 <= stamp_ns - self._last_ns < 1e9 / MAX_RATE_HZ:
            return
        self._last_ns = stamp_ns
        msg = JointState()
        msg.header = header
        msg.name = list(names_for(header.frame_id))
        wrap = wrap_fraction(inflation_kpa, wrap_kpa)
        msg.position = [wrap, *table.at(inflation_kpa)]
        try:
            pub.publish(msg)
        except Exception:
            if self.node.context.ok():
                raise
            # Ctrl-C: rclpy shut its context down under this I/O thread; nothing to send to.
