"""recorder_node: record a gripper's topics to an MCAP ROS 2 bag with the project's own writer
(octogripper_ros/recording.py; no rosbag2 needed), e.g. from a launch file's `record:=PATH`.

  ros2 run octogripper_ros recorder_node --ros-args -p path:=run.mcap [-r __ns:=/left]

Relative topics resolve in the node's namespace, so a recorder beside a namespaced gripper
records that gripper. The messages are recorded as the CDR bytes DDS delivered (raw
subscriptions: nothing is decoded or re-encoded); the file is complete once the node stops
(Ctrl-C): `ros2 bag info PATH`, `octogripper-plot PATH`.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..parameters import Param
from ..recording import GRIPPER_TOPICS, McapBag, Qos, RecordingError, Topic
from ..settings import SettingsError
from .common import check_no_unknown_parameters, declare_all, run_node

PARAMS = [Param("path", "", "the MCAP file to write (its folder is made)")]


def message_class(type_name: str) -> Any:
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def subscription_qos(qos: Qos) -> QoSProfile:
    return QoSProfile(
        depth=1000,  # a recorder takes everything: a busy moment must not drop samples
        reliability=ReliabilityPolicy.RELIABLE if qos.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(
            DurabilityPolicy.TRANSIENT_LOCAL if qos.transient_local else DurabilityPolicy.VOLATILE
        ),
    )


class RecorderNode(Node):
    def __init__(
        self,
        name: str = "octogripper_recorder",
        topics: Sequence[Topic] = GRIPPER_TOPICS,
        **kwargs: Any,
    ) -> None:
        kwargs.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(name, **kwargs)
        values = declare_all(self, PARAMS)
        check_no_unknown_parameters(self, PARAMS)
        if not values["path"]:
            raise SettingsError("parameter 'path': name the MCAP file to write")
        try:
            self.bag = McapBag(values["path"])
            for topic in topics:
                resolved = self.resolve_topic_name(topic.name)
                self.bag.add(resolved, topic.type_name, topic.qos)
                self.create_subscription(
                    message_class(topic.type_name),
                    resolved,
                    self._writer_for(resolved),
                    subscription_qos(topic.qos),
                    raw=True,
                )
        except RecordingError as exc:
            raise SettingsError(f"parameter 'path': {exc}") from exc
        self.get_logger().info(f"recording {len(topics)} topics to {self.bag.path}")

    def _writer_for(self, topic: str) -> Any:
        def write(cdr: bytes, info: Any) -> None:
            now = self.get_clock().now().nanoseconds
            self.bag.write(topic, cdr, now, int(info["source_timestamp"]) or now)

        return write

    def close(self) -> None:
        """Finish the file (its summary: what `ros2 bag info` reads)."""
        self.bag.close()
        text = f"recorded {self.bag.count} messages to {self.bag.path}"
        if self.context.ok():
            self.get_logger().info(text)
        else:  # stopped by Ctrl-C: rclpy's context (and /rosout) is already gone
            print(f"[{self.get_name()}] {text}", file=sys.stderr)


def main() -> int:
    return run_node(RecorderNode)


if __name__ == "__main__":
    raise SystemExit(main())
