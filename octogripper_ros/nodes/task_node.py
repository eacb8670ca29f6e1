"""task_node: attach -> lift -> wrap -> transport -> deliver, on the driver's interface.

Wiring only: TaskCore (octogripper_ros.task) decides; this node feeds it the driver's pressures,
link health and arm answers, and carries out its actions through the driver's topics/services.

  services   grip, release, start_task, abort   std_srvs/Trigger
  action     gripper_cmd (control_msgs/action/GripperCommand, nodes/gripper_action.py)
  publishes  task_phase (std_msgs/String, transient-local), inflation_setpoint (to the driver),
             /diagnostics (task health)
  subscribes inflation_pressure, vacuum_pressure, driver_state (link, lifecycle and board
             faults: see nodes/driver_state.py; task/driver_watch.py turns them into one cause,
             told once), joy (sensor_msgs/Joy: two-button teleop like the paper's handheld
             bulb handle)
"""

from __future__ import annotations

import threading
from collections.abc import Awaitable, Callable
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.client import Client
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from rclpy.task import Future
from sensor_msgs.msg import FluidPressure, Joy
from std_msgs.msg import Float64, String
from std_srvs.srv import SetBool, Trigger

from ..reporting import CauseLog, LogLine
from ..task import (
    Action,
    ArmResult,
    CallArm,
    Decision,
    DriverFault,
    Finished,
    Log,
    Phase,
    PhaseChanged,
    Reason,
    SetInflation,
    SetVacuum,
    TaskCore,
    TaskRequest,
    Vent,
)
from ..task.driver_calls import Call, CallKind, DriverCalls
from ..task.driver_watch import DriverWatch, Report
from . import driver_state
from .common import check_no_unknown_parameters, declare_all, run_node, steady_clock, steady_now
from .gripper_action import ACTION_PARAMS, REQUESTS_QOS, GripperAction
from .task_diagnostics import task_status
from .task_params import PARAMS, task_profile, wrap_for_object

__all__ = ["PARAMS", "TaskNode", "main", "wrap_for_object"]

ARM_MOTIONS = ("lift", "transport", "deliver")


class TaskNode(Node):
    def __init__(self, name: str = "octogripper_task", **kwargs: Any) -> None:
        kwargs.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(name, **kwargs)
        self.values = v = declare_all(self, PARAMS)
        self.task_config, self.contact_config = task_profile(v)
        self.core = TaskCore(self.task_config, self.contact_config, self._now())
        # The core is single-threaded: one caller at a time (the gripper action shares it).
        self._lock = threading.RLock()
        self._waiters: dict[int, Future] = {}  # grip attempt -> its pending answer
        self._joy_buttons: tuple[bool, bool] = (False, False)
        # A Joy stream at 50 Hz, or the driver's 1 Hz state, must not log a line each.
        self._causes = CauseLog()
        self.driver = DriverWatch(v["link_timeout_s"], self._causes)
        self.driver_calls = DriverCalls()  # vent and set_vacuum, in the machine's order
        # The same requests as a standard action, made before any callback can reach it.
        self.gripper_action = GripperAction(
            self, self.core, self._lock, self.submit, self.not_ready
        )

        # Reentrant, for callers who compose these nodes in a multi-threaded executor; the
        # package itself spins them single-threaded (a waiting grip is a coroutine).
        services = ReentrantCallbackGroup()
        driver_calls = ReentrantCallbackGroup()
        self._ticks = MutuallyExclusiveCallbackGroup()
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.phase_pub = self.create_publisher(String, "task_phase", latched)
        self.setpoint_pub = self.create_publisher(Float64, "inflation_setpoint", 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.vacuum_client = self.create_client(SetBool, "set_vacuum", callback_group=driver_calls)
        self.vent_client = self.create_client(Trigger, "vent", callback_group=driver_calls)
        self.arm_clients = {
            motion: self.create_client(Trigger, service, callback_group=driver_calls)
            for motion in ARM_MOTIONS
            if (service := self.task_config.arm(motion)[1])
        }
        self.create_subscription(
            FluidPressure,
            "inflation_pressure",
            lambda m: self._on_pressure(m, inflation=True),
            qos_profile_sensor_data,
        )
        self.create_subscription(
            FluidPressure,
            "vacuum_pressure",
            lambda m: self._on_pressure(m, inflation=False),
            qos_profile_sensor_data,
        )
        self.create_subscription(
            DiagnosticStatus, driver_state.TOPIC, self._on_driver_state, driver_state.QOS
        )
        self.create_subscription(Joy, "joy", self._on_joy, 10)
        for request in TaskRequest:
            self.create_service(
                Trigger,
                request.value,
                self._handler(request),
                qos_profile=REQUESTS_QOS,
                callback_group=services,
            )
        # Phase timeouts and the detector's debounce are hardware timing: the steady clock,
        # which a simulator's /clock (use_sim_time) can neither pause nor rewind.
        clock = steady_clock()
        self.create_timer(
            1.0 / v["tick_rate_hz"], self._tick, callback_group=self._ticks, clock=clock
        )
        self.create_timer(1.0, self._publish_diagnostics, clock=clock)
        self._publish_phase(Phase.IDLE)
        check_no_unknown_parameters(self, [*PARAMS, *ACTION_PARAMS])

    def destroy_node(self) -> None:
        # rclpy's destroy_node leaves action servers (waitables) alive, and with them the node.
        self.gripper_action.destroy()
        super().destroy_node()

    # --- time ---------------------------------------------------------------------------

    def _now(self) -> float:
        """Steady seconds: what the machine's timeouts and the detector run on."""
        return steady_now()

    # --- inputs -------------------------------------------------------------------------

    def _on_pressure(self, msg: FluidPressure, inflation: bool) -> None:
        kpa = (msg.fluid_pressure - self.values["ambient_pressure_pa"]) / 1000.0
        # Arrival on the steady clock, not the stamp: stamps follow the node clock (a
        # simulator's /clock with use_sim_time), the detector's debounce must not.
        t = self._now()
        with self._lock:
            self._follow_driver(self.driver.on_sample(t), t)
            self._execute(
                self.core.on_pressures(t, kpa if inflation else None, None if inflation else kpa)
            )

    def _on_driver_state(self, msg: DiagnosticStatus) -> None:
        """The driver's own word on its link, lifecycle and the board's faults, whatever its
        name (at 1 Hz: DriverWatch tells a cause once, and the machine gets it once)."""
        now = self._now()
        try:
            driver = driver_state.read(msg)
        except driver_state.DriverStateError as exc:  # not a driver's: changes nothing
            text = f"a driver_state message ignored: {exc}"
            self._log(self._causes.report("driver_state", "unreadable", now, "warn", text))
            return
        with self._lock:
            self._log(self._causes.clear("driver_state", now, "driver_state readable again"))
            self._follow_driver(self.driver.on_state(driver, now), now)

    def _tick(self) -> None:
        now = self._now()
        with self._lock:
            self._follow_driver(self.driver.tick(now), now)
            calls, failures = self.driver_calls.tick(now)
            self._call_driver(calls)
            for failure in failures:
                self._report_driver_failure(failure)
            self._execute(self.core.tick(now))

    def _follow_driver(self, report: Report, now: float) -> None:
        for line in report.lines:
            self._log(line)
        for event in report.events:
            self._execute(self.core.on_event(event, now))

    def _handler(
        self, request: TaskRequest
    ) -> Callable[[Trigger.Request, Trigger.Response], Awaitable[Trigger.Response]]:
        # rclpy awaits a callback only if it is itself a coroutine function (not a lambda).
        async def handle(_req: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
            return await self._on_request(request, response)

        return handle

    async def _on_request(
        self, request: TaskRequest, response: Trigger.Response
    ) -> Trigger.Response:
        """Answer a request; a grip is a coroutine that answers once the object is held or
        the attempt failed, while the executor keeps serving telemetry and other calls."""
        with self._lock:
            decision = self.submit(request)
            waiting: tuple[int, Future] | None = None  # a grip's attempt and its answer
            if (
                decision.accepted
                and request is TaskRequest.GRIP
                and decision.attempt_id is not None
            ):
                waiting = (decision.attempt_id, Future())
                last = self.core.machine.last_finished
                if last is not None and last.attempt_id == decision.attempt_id:
                    waiting[1].set_result(last)  # it ended inside its own request
                else:
                    self._waiters[waiting[0]] = waiting[1]
        if not decision.accepted:
            response.success = False
            response.message = f"refused ({decision.reason}): {decision.text}"
            return response
        if waiting is None:  # start_task, release, abort answer at once; task_phase shows progress
            response.success, response.message = True, decision.text
            return response
        attempt_id, outcome = waiting
        timer = self.create_timer(
            self.values["grip_timeout_s"],
            lambda: outcome.done() or outcome.set_result(None),
            clock=steady_clock(),
        )
        finished = await outcome
        self.destroy_timer(timer)
        if finished is None:
            with self._lock:
                self._waiters.pop(attempt_id, None)
                self.submit(TaskRequest.ABORT)
            response.success = False
            response.message = f"no outcome within {self.values['grip_timeout_s']:.0f} s: aborted"
            return response
        response.success = finished.success
        response.message = f"{finished.outcome} ({finished.reason}): {finished.text}"
        return response

    def submit(self, request: TaskRequest, wrap_kpa: float | None = None) -> Decision:
        """The one way in for grip/release/start_task/abort: the services and the action.

        `wrap_kpa` lowers a grip's wrap pressure (the action's effort cap)."""
        with self._lock:
            if request in (TaskRequest.GRIP, TaskRequest.START_TASK) and (why := self.not_ready()):
                return Decision(False, Reason.NOT_READY, why)
            decision = self.core.request(request, self._now(), wrap_kpa)
            self._execute(decision.actions)
            return decision

    def not_ready(self) -> str:
        """Why an attempt cannot start now ('' if it can): it needs the driver's interface."""
        if why := self.driver.why_not_ready(self._now()):
            return why
        missing = [
            c.srv_name for c in (self.vacuum_client, self.vent_client) if not c.service_is_ready()
        ]
        return f"driver services not available: {', '.join(missing)}" if missing else ""

    def _on_joy(self, msg: Joy) -> None:
        """Hold-to-act buttons, as on the paper's handheld bulb handle; only while no task runs."""

        def pressed(index: int) -> bool:
            return index < len(msg.buttons) and bool(msg.buttons[index])

        buttons = (
            pressed(self.values["joy_bend_button"]),
            pressed(self.values["joy_suction_button"]),
        )
        if buttons == self._joy_buttons:
            return
        with self._lock:
            phase = self.core.machine.phase
        if phase not in (Phase.IDLE, Phase.FAULT):
            text = f"joy ignored: task is in phase {phase}"
            self._log(self._causes.report("joy", str(phase), self._now(), "warn", text))
            return
        self._log(self._causes.clear("joy", self._now(), "joy accepted again"))
        bend, suction = buttons
        if bend != self._joy_buttons[0]:
            kpa = self.task_config.wrap_kpa if bend else 0.0
            self.setpoint_pub.publish(Float64(data=kpa * 1000.0))
        if suction != self._joy_buttons[1]:
            with self._lock:
                self._call_driver(self.driver_calls.vacuum(suction, self._now()))
        self._joy_buttons = buttons

    # --- actions ------------------------------------------------------------------------

    def _execute(self, actions: list[Action]) -> None:
        for action in actions:
            match action:
                case SetVacuum(on=on):
                    self._call_driver(self.driver_calls.vacuum(on, self._now()))
                case SetInflation(kpa=kpa):
                    self.setpoint_pub.publish(Float64(data=kpa * 1000.0))
                case Vent():
                    self._call_driver(self.driver_calls.vent(self._now()))
                case CallArm():
                    self._call_arm(action)
                case PhaseChanged():
                    self._publish_phase(action.phase)
                    self.get_logger().info(
                        f"phase {action.previous} -> {action.phase} ({action.reason}): "
                        f"{action.text}"
                    )
                case Finished():
                    self.get_logger().info(
                        f"{action.flow} attempt {action.attempt_id}: {action.outcome} "
                        f"({action.reason}) {action.text}"
                    )
                    outcome = self._waiters.pop(action.attempt_id, None)
                    if outcome is not None and not outcome.done():
                        outcome.set_result(action)
                    self.gripper_action.on_finished(action)
                case Log(level=level, text=text):
                    self._log(LogLine(level, text))

    def _log(self, line: LogLine | None) -> None:
        """Log a line (None: a repeat a CauseLog counted instead)."""
        if line is None:
            return
        # rclpy fixes a call site's severity at its first call: one call site per severity.
        if line.level == "info":
            self.get_logger().info(line.text)
        elif line.level == "warn":
            self.get_logger().warning(line.text)
        else:
            self.get_logger().error(line.text)

    def _call_driver(self, calls: list[Call]) -> None:
        """Make the calls DriverCalls let out now (called with the lock held)."""
        for call in calls:
            vacuum = call.kind is CallKind.VACUUM
            client: Client = self.vacuum_client if vacuum else self.vent_client
            if not client.service_is_ready():
                self._on_driver_answer(call, False, "the service is not available")
                continue
            request = SetBool.Request(data=call.on) if vacuum else Trigger.Request()
            future = client.call_async(request)
            future.add_done_callback(lambda f, call=call: self._on_answer_future(call, f))

    def _on_answer_future(self, call: Call, future: Future) -> None:
        result = future.result()
        with self._lock:
            if result is None:
                self._on_driver_answer(call, False, "no answer")
            else:
                self._on_driver_answer(call, result.success, result.message)

    def _on_driver_answer(self, call: Call, ok: bool, text: str) -> None:
        calls, failure = self.driver_calls.answered(call.call_id, ok, text, self._now())
        self._call_driver(calls)
        if failure:
            self._report_driver_failure(failure)

    def _report_driver_failure(self, text: str) -> None:
        self.get_logger().error(text)
        with self._lock:
            self._execute(self.core.on_event(DriverFault(text), self._now()))

    def _call_arm(self, action: CallArm) -> None:
        client = self.arm_clients.get(action.motion)
        if client is None or not client.service_is_ready():
            self._feed_arm(
                ArmResult(action.call_id, False, f"arm service {action.service} is not available")
            )
            return
        future = client.call_async(Trigger.Request())
        future.add_done_callback(
            lambda f: self._feed_arm(
                ArmResult(
                    action.call_id,
                    bool(f.result() and f.result().success),
                    f.result().message if f.result() else "no answer",
                )
            )
        )

    def _feed_arm(self, result: ArmResult) -> None:
        with self._lock:
            self._execute(self.core.on_event(result, self._now()))

    def _publish_phase(self, phase: Phase) -> None:
        self.phase_pub.publish(String(data=phase.value))

    # --- diagnostics --------------------------------------------------------------------

    def _publish_diagnostics(self) -> None:
        with self._lock:
            status = task_status(
                self.get_fully_qualified_name(),
                self.core,
                self.core.machine.status().link_ok,
                self.driver.last_problem,
                self.values["profile"],
            )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(array)


def main() -> int:
    return run_node(TaskNode)


if __name__ == "__main__":
    raise SystemExit(main())
