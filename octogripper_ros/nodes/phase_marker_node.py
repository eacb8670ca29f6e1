"""phase_marker_node: the task phase as text in RViz (it has no display for std_msgs/String).

subscribes  task_phase    std_msgs/String (transient-local, as task_node publishes it)
publishes   phase_marker  visualization_msgs/Marker TEXT_VIEW_FACING, latched, above the
                          arm's base in `frame_id` ('' = <namespace>/octogripper, the driver's)
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String
from visualization_msgs.msg import Marker

from ..parameters import Param
from .common import check_no_unknown_parameters, declare_all, run_node
from .driver_params import frame_id

PARAMS = [Param("frame_id", "", "frame of the text ('' = <namespace>/octogripper)")]
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def phase_text(phase: str, frame: str) -> Marker:
    marker = Marker()
    marker.header.frame_id = frame
    marker.ns, marker.id = "task_phase", 0
    marker.type, marker.action = Marker.TEXT_VIEW_FACING, Marker.ADD
    marker.pose.position.z = 0.06
    marker.pose.orientation.w = 1.0
    marker.scale.z = 0.02  # text height, m
    marker.color.r = marker.color.g = marker.color.b = marker.color.a = 1.0
    marker.text = phase
    return marker


class PhaseMarkerNode(Node):
    def __init__(self, name: str = "octogripper_phase_marker", **kwargs: Any) -> None:
        kwargs.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(name, **kwargs)
        values = declare_all(self, PARAMS)
        check_no_unknown_parameters(self, PARAMS)
        self.frame = frame_id(values["frame_id"], self.get_namespace())
        self.pub = self.create_publisher(Marker, "phase_marker", LATCHED)
        self.create_subscription(String, "task_phase", self._on_phase, LATCHED)

    def _on_phase(self, msg: String) -> None:
        marker = phase_text(msg.data, self.frame)
        marker.header.stamp = self.get_clock().now().to_msg()
        self.pub.publish(marker)


def main() -> int:
    return run_node(PhaseMarkerNode)


if __name__ == "__main__":
    raise SystemExit(main())
