"""The task node's control_msgs/action/GripperCommand server, for MoveIt, ros2_control clients
and BehaviorTree.ROS2 action nodes.

Wiring only: GripperGoals (octogripper_ros.task.gripper_goal, where the meaning of every field,
preemption and cancel are documented) decides; this moves goals, cancels, feedback and results
between rclpy's ActionServer and it, and reaches the task machine only through the `submit` it
is given: the task node's, the path its grip/release/start_task/abort services take.

  action     gripper_cmd (parameter gripper_action, relative: __ns:=/left gives /left/gripper_cmd)
  publishes  /diagnostics (the last goal's outcome and reason)

Timing (feedback, timeouts) runs on the steady clock; goal stamps are rclpy's, on the node clock.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from control_msgs.action import GripperCommand
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.task import Future

from ..model.geometry import Design
from ..parameters import Param
from ..reporting import CauseLog
from ..task import Finished, TaskCore
from ..task.effort import EffortModel
from ..task.gripper_goal import GoalEnd, GoalKind, GoalSettings, GoalStatus, GripperGoals, Submit
from .common import declare_all

ACTION_PARAMS = [
    Param("gripper_action", "gripper_cmd", "name of the control_msgs/GripperCommand action"),
    Param(
        "grip_position_threshold",
        0.5,
        "goal command.position above this grips; at or below it releases",
        -1e6,
        1e6,
    ),
    Param("feedback_rate_hz", 20.0, "action feedback rate while a goal runs", 10.0, 200.0),
    Param(
        "release_timeout_s",
        5.0,
        "a release goal aborts if both lines are not near ambient by then",
        0.1,
        600.0,
    ),
]


# Requests queue rather than vanish in a storm (100 goals or calls in a second, several
# clients): the services' default history keeps 10, and while the executor worked through the
# first ones the rest were dropped unanswered (measured: 28 of 63 goals never reached the
# server, their clients waiting for ever). Reliable and volatile, as the default.
REQUESTS_QOS = QoSProfile(depth=1000)


def goal_key(handle: ServerGoalHandle) -> str:
    return bytes(handle.goal_id.uuid).hex()


class GripperAction:
    """The action server on `node` over `core`, which the node's own callbacks share: `lock` is
    the one lock over the core, `submit` the node's one way into it, `not_ready` why a grip
    cannot start now ('' if it can). Declares ACTION_PARAMS on `node`."""

    def __init__(
        self,
        node: Node,
        core: TaskCore,
        lock: threading.RLock,
        submit: Submit,
        not_ready: Callable[[], str],
    ) -> None:
        self.node, self.lock, self.not_ready = node, lock, not_ready
        values = declare_all(node, ACTION_PARAMS)
        settings = GoalSettings(
            grip_threshold=values["grip_position_threshold"],
            grip_timeout_s=node.get_parameter("grip_timeout_s").value,
            release_timeout_s=values["release_timeout_s"],
        )
        effort = EffortModel(Design(alpha_deg=core.machine.config.arm_taper_deg))
        self.goals = GripperGoals(core, settings, effort, submit)
        self._ends: dict[str, Future] = {}  # accepted goal -> its GoalEnd
        self._handles: dict[str, ServerGoalHandle] = {}
        self._last: GoalEnd | None = None  # how the last goal ended
        # A client retrying a refused goal at 10 Hz must not log 10 lines a second.
        self._rejections = CauseLog()
        self.name = values["gripper_action"]
        self.server = ActionServer(
            node,
            GripperCommand,
            self.name,
            execute_callback=self._execute,
            goal_callback=self._on_goal,
            handle_accepted_callback=self._on_accepted,
            cancel_callback=self._on_cancel,
            callback_group=ReentrantCallbackGroup(),  # an executing goal is a coroutine
            goal_service_qos_profile=REQUESTS_QOS,
            cancel_service_qos_profile=REQUESTS_QOS,
            result_service_qos_profile=REQUESTS_QOS,
        )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        node.create_timer(1.0 / values["feedback_rate_hz"], self._tick, clock=steady)
        self.diag_pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        node.create_timer(1.0, self._publish_diagnostics, clock=steady)

    def destroy(self) -> None:
        self.server.destroy()

    # --- rclpy callbacks ----------------------------------------------------------------

    def _on_goal(self, goal: GripperCommand.Goal) -> GoalResponse:
        position, effort = goal.command.position, goal.command.max_effort
        with self.lock:
            why = self.goals.check(position, effort)
            if not why and self.goals.kind_of(position) is GoalKind.GRIP:
                why = self.not_ready()
        now = _now()
        if why:
            cause = why.split(" (got ")[0]  # the rule broken, whatever the value
            line = self._rejections.report(
                "goal", cause, now, "warn", f"gripper goal rejected: {why}"
            )
            if line is not None:
                self.node.get_logger().warning(line.text)
            return GoalResponse.REJECT
        if line := self._rejections.clear("goal", now, "gripper goals accepted again"):
            self.node.get_logger().info(line.text)
        return GoalResponse.ACCEPT

    def _on_accepted(self, handle: ServerGoalHandle) -> None:
        key = goal_key(handle)
        self._ends[key], self._handles[key] = Future(), handle
        command = handle.request.command
        with self.lock:
            kind = self.goals.kind_of(command.position)
            self.node.get_logger().info(
                f"gripper goal {key[:8]}: {kind} (position {command.position:g}, "
                f"max_effort {command.max_effort:g} N)"
            )
            self._resolve(self.goals.start(key, command.position, command.max_effort, _now()))
        handle.execute()

    def _on_cancel(self, handle: ServerGoalHandle) -> CancelResponse:
        with self.lock:
            self._resolve(self.goals.cancel(goal_key(handle)))
        return CancelResponse.ACCEPT

    async def _execute(self, handle: ServerGoalHandle) -> GripperCommand.Result:
        key = goal_key(handle)
        self._publish_feedback()  # the first feedback right away, then at feedback_rate_hz
        end: GoalEnd = await self._ends[key]
        self._ends.pop(key, None)
        self._handles.pop(key, None)
        s = end.state
        result = GripperCommand.Result(
            position=s.position, effort=s.effort, stalled=s.stalled, reached_goal=s.reached_goal
        )
        text = f"gripper goal {key[:8]}: {end.status} ({end.reason}): {end.text}"
        if end.status is GoalStatus.SUCCEEDED:
            handle.succeed()
        elif end.status is GoalStatus.CANCELED and handle.is_cancel_requested:
            handle.canceled()
        else:
            handle.abort()
        if end.status is GoalStatus.ABORTED and end.reason != "preempted":
            self.node.get_logger().warning(text)  # a failure: why is worth a warning
        else:
            self.node.get_logger().info(text)  # preemption is how clients steer a gripper
        return result

    # --- from the task node and the timer -----------------------------------------------

    def on_finished(self, finished: Finished) -> None:
        """Every attempt the task machine ends (called with the lock held)."""
        self._resolve(self.goals.on_finished(finished))

    def _tick(self) -> None:
        with self.lock:
            self._resolve(self.goals.poll(_now()))
        self._publish_feedback()

    def _resolve(self, ends: list[GoalEnd]) -> None:
        for end in ends:
            future = self._ends.get(end.goal_id)
            if future is not None and not future.done():
                future.set_result(end)
            self._last = end

    def _publish_feedback(self) -> None:
        with self.lock:
            key = self.goals.active_id
            handle = self._handles.get(key) if key else None
            if handle is None or not handle.is_active:
                return
            state = self.goals.state()
        handle.publish_feedback(
            GripperCommand.Feedback(
                position=state.position,
                effort=state.effort,
                stalled=state.stalled,
                reached_goal=state.reached_goal,
            )
        )

    def _publish_diagnostics(self) -> None:
        with self.lock:
            active = self.goals.active_id
        diag = DiagnosticStatus(
            name=f"{self.node.get_fully_qualified_name()}: {self.name}",
            hardware_id=self.node.get_fully_qualified_name(),
        )
        values = {"active_goal": active or ""}
        end = self._last
        if end is not None:
            values |= {"last_goal": end.goal_id, "last_status": end.status.value}
            values |= {"last_reason": end.reason, "last_text": end.text}
        if end is not None and end.status is GoalStatus.ABORTED and not active:
            diag.level, diag.message = DiagnosticStatus.WARN, f"last goal aborted: {end.text}"
        else:
            diag.level = DiagnosticStatus.OK
            diag.message = f"goal {active[:8]} active" if active else "no goal active"
        diag.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        array = DiagnosticArray(status=[diag])
        array.header.stamp = self.node.get_clock().now().to_msg()
        self.diag_pub.publish(array)


def _now() -> float:
    return time.monotonic()
