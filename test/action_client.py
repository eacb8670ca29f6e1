"""A control_msgs/GripperCommand client as MoveIt drives one: send a goal, follow the feedback,
take the result, cancel. Its node is spun elsewhere (ros_helpers.spinning); every wait here has
a deadline."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Any

from action_msgs.msg import GoalStatus
from control_msgs.action import GripperCommand
from rclpy.action import ActionClient
from rclpy.node import Node

STATUS = {
    GoalStatus.STATUS_SUCCEEDED: "succeeded",
    GoalStatus.STATUS_ABORTED: "aborted",
    GoalStatus.STATUS_CANCELED: "canceled",
}


def wait_for(future: Any, timeout: float, what: str) -> Any:
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    if not done.wait(timeout):
        raise AssertionError(f"timed out after {timeout:.1f} s waiting for {what}")
    return future.result()


@dataclass(frozen=True)
class Outcome:
    status: str
    result: Any  # GripperCommand.Result


class GripperClient:
    def __init__(self, node: Node, name: str = "gripper_cmd") -> None:
        self.client = ActionClient(node, GripperCommand, name)
        self.lock = threading.Lock()
        self.feedback: list[tuple[float, Any]] = []  # (arrival, steady clock; Feedback)

    def send(self, position: float, max_effort: float = 0.0, timeout: float = 5.0) -> Any:
        """The goal handle the server answered with (`.accepted` tells)."""
        if not self.client.wait_for_server(timeout_sec=timeout):
            raise AssertionError("gripper action server did not appear")
        goal = GripperCommand.Goal()
        goal.command.position, goal.command.max_effort = position, max_effort
        future = self.client.send_goal_async(goal, feedback_callback=self._on_feedback)
        return wait_for(future, timeout, "the goal's answer")

    def outcome(self, handle: Any, timeout: float = 20.0) -> Outcome:
        response = wait_for(handle.get_result_async(), timeout, "the goal's result")
        return Outcome(STATUS.get(response.status, str(response.status)), response.result)

    def cancel(self, handle: Any, timeout: float = 5.0) -> Any:
        return wait_for(handle.cancel_goal_async(), timeout, "the cancel answer")

    def feedback_since(self, t0: float) -> list[tuple[float, Any]]:
        with self.lock:
            return [(t, f) for t, f in self.feedback if t >= t0]

    def _on_feedback(self, message: Any) -> None:
        with self.lock:
            self.feedback.append((time.monotonic(), message.feedback))
