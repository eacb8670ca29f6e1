"""Driving a lifecycle node and its parameters the way `ros2 lifecycle` and `ros2 param` do."""

from __future__ import annotations

import threading
from typing import Any, ClassVar

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.msg import Log
from rcl_interfaces.srv import SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_helpers import call

TRANSITIONS = {
    "configure": Transition.TRANSITION_CONFIGURE,
    "activate": Transition.TRANSITION_ACTIVATE,
    "deactivate": Transition.TRANSITION_DEACTIVATE,
    "cleanup": Transition.TRANSITION_CLEANUP,
    "shutdown": Transition.TRANSITION_ACTIVE_SHUTDOWN,
}


def change_state(user: Node, node: str, transition: str, timeout: float = 10.0) -> bool:
    """`ros2 lifecycle set <node> <transition>`; True if the transition succeeded. By label
    too, as the CLI picks it: 'shutdown' is the one the present state offers."""
    request = ChangeState.Request()
    request.transition.id = TRANSITIONS[transition]
    request.transition.label = transition
    return call(user, ChangeState, f"{node}/change_state", request, timeout).success


def get_state(user: Node, node: str) -> str:
    """`ros2 lifecycle get <node>`."""
    return call(user, GetState, f"{node}/get_state", GetState.Request()).current_state.label


def set_parameter(user: Node, node: str, name: str, value: Any) -> tuple[bool, str]:
    """`ros2 param set <node> <name> <value>`: (successful, reason)."""
    request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    result = call(user, SetParameters, f"{node}/set_parameters", request).results[0]
    return result.successful, result.reason


class RosoutLog:
    """Every line a node logs, as /rosout carries it (what `ros2 topic echo /rosout` shows)."""

    LEVELS: ClassVar[dict[int, str]] = {
        Log.DEBUG: "debug",
        Log.INFO: "info",
        Log.WARN: "warn",
        Log.ERROR: "error",
    }

    def __init__(self, user: Node, node_name: str) -> None:
        self.node_name = node_name
        self.lock = threading.Lock()
        self.lines: list[tuple[str, str]] = []
        qos = QoSProfile(
            depth=1000,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,  # /rosout keeps the last lines
        )
        user.create_subscription(Log, "/rosout", self._on_log, qos)

    def _on_log(self, msg: Log) -> None:
        if msg.name.endswith(self.node_name):
            with self.lock:
                self.lines.append((self.LEVELS.get(msg.level, str(msg.level)), msg.msg))

    def matching(self, text: str, level: str | None = None) -> list[str]:
        with self.lock:
            return [m for lvl, m in self.lines if text in m and level in (None, lvl)]
