"""driver_node: the gripper's hardware abstraction as a managed (lifecycle) ROS 2 node.

Wiring only: GripperHardware (octogripper_ros.hardware) does the work.

Interface (names relative, so a namespace separates two grippers):
  publishes  inflation_pressure, vacuum_pressure  sensor_msgs/FluidPressure, Pa absolute
             arm_shape                            visualization_msgs/Marker
             /diagnostics                         diagnostic_msgs/DiagnosticArray, 1 Hz
  subscribes inflation_setpoint                   std_msgs/Float64, Pa gauge (0 .. max)
             driver_state                         diagnostic_msgs/DiagnosticStatus, latched:
                                                  link, faults, refusals (nodes/driver_state.py)
  services   set_vacuum (std_srvs/SetBool), vent, clear_faults (std_srvs/Trigger): they
             answer asynchronously, so no callback ever waits on the wire

Lifecycle (docs/ROS_NODES.md): configure reads the parameters and opens the port(s) (FAILURE,
with the reason, if a port cannot be opened), activate starts commanding and publishing,
deactivate vents, cleanup closes the port(s), shutdown ends the process. An error in a
transition vents, closes the port(s) and reports. Services always exist and say why they refuse
while the driver is not active. With autostart (default) the node configures (retrying until
the port can be opened) and activates itself.

Time: hardware timing (control loop, ramp, dwell, diagnostics period) runs on the steady clock,
so `use_sim_time` cannot freeze the hardware; message stamps use the node's clock.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable
from concurrent.futures import Future as ConcurrentFuture
from functools import wraps
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rclpy.task import Future
from rclpy.timer import Timer
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import Marker

from ..driver_settings import transports_for
from ..futures import then
from ..hardware import GripperHardware, Line, Sample
from ..link import DeviceError, LinkState
from ..model.errors import ModelError
from ..model.geometry import Design
from ..reporting import CauseLog, LogLine
from ..safety import EnvelopeError
from ..sim.factory import SimBoards
from ..sim.pty_runner import PtyBoardRunner
from ..transport import PortRouter
from . import driver_state
from .arm_marker import arm_marker
from .common import (
    ParameterError,
    check_no_unknown_parameters,
    coerce,
    declare_all,
    read_all,
    run_node,
    steady_clock,
    steady_now,
)
from .driver_diagnostics import SampleWindow, link_status, pressures_status, unconfigured_status
from .driver_params import (
    PARAMS,
    SPECS,
    frame_id,
    parameter_refusal,
    port_problem,
    settings_from,
)

__all__ = ["PARAMS", "DriverNode", "main", "settings_from"]

SUCCESS, FAILURE, ERROR = (
    TransitionCallbackReturn.SUCCESS,
    TransitionCallbackReturn.FAILURE,
    TransitionCallbackReturn.ERROR,
)


Transition = Callable[["DriverNode", LifecycleState], TransitionCallbackReturn]


def transition(body: Transition) -> Transition:
    """A lifecycle callback whose unexpected exception is logged with its cause, then ERROR
    (rclpy would turn it into ERROR silently); on_error then vents and reports it."""

    @wraps(body)
    def run(self: DriverNode, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            return body(self, state)
        except Exception as exc:
            self._error_cause = f"{body.__name__.removeprefix('on_')}: {type(exc).__name__}: {exc}"
            self.get_logger().error(f"lifecycle transition failed: {self._error_cause}")
            return ERROR

    return run


class DriverNode(LifecycleNode):
    def __init__(self, name: str = "octogripper_driver", **kwargs: Any) -> None:
        kwargs.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(name, **kwargs)
        self.values = declare_all(self, PARAMS)
        check_no_unknown_parameters(self, PARAMS)
        settings_from(self.values)  # a bad start-up configuration stops the node here
        self.finished = Future()  # done at shutdown: run_node then ends the process
        self.hardware: GripperHardware | None = None
        self._active = False
        self._error_cause = ""
        self._configure_problem = ""
        self._activity_timers: list[Timer] = []  # not `_timers`: rclpy's Node owns that name
        self._causes = CauseLog(self.values["log_reminder_s"])
        self._log_lock = threading.Lock()
        self._window = SampleWindow(steady_now())
        self._pubs: dict[Line, Any] = {}
        self._shape_pub: Any = None
        self._design = Design(alpha_deg=self.values["arm_taper_deg"])
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._state_pub = self.create_publisher(
            DiagnosticStatus, driver_state.TOPIC, driver_state.QOS
        )
        self._state_lock = threading.Lock()
        self._last_state: object = None
        self.create_subscription(Float64, "inflation_setpoint", self._on_setpoint, 10)
        # A service that awaits the board must not hold the node's default (mutually exclusive)
        # callback group: timers and subscriptions run meanwhile. The guard condition wakes the
        # executor when an answer arrives on an I/O thread, so the awaiting service resumes.
        services = ReentrantCallbackGroup()
        self.create_service(SetBool, "set_vacuum", self._on_set_vacuum, callback_group=services)
        self.create_service(Trigger, "vent", self._on_vent, callback_group=services)
        self.create_service(Trigger, "clear_faults", self._on_clear_faults, callback_group=services)
        self._wake = self.create_guard_condition(lambda: None, callback_group=services)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.create_timer(1.0, self._tick_diagnostics, clock=steady_clock())
        self._autostart_timer = None
        if self.values["autostart"]:
            self._autostart()

    # --- lifecycle ---------------------------------------------------------------------------

    @property
    def state_label(self) -> str:
        """'unconfigured', 'inactive' or 'active' (what `ros2 lifecycle get` says)."""
        if self.hardware is None:
            return "unconfigured"
        return "active" if self._active else "inactive"

    def _autostart(self) -> None:
        """Configure (retrying while a port cannot be opened), then activate."""
        if self.hardware is None and self.trigger_configure() != SUCCESS:
            if self._autostart_timer is None:
                self._autostart_timer = self.create_timer(
                    self.values["reconnect_period_s"], self._autostart_retry, clock=steady_clock()
                )
            return
        self._stop_autostart()
        self.trigger_activate()

    def _autostart_retry(self) -> None:
        if self.state_label != "unconfigured" or self.finished.done():
            self._stop_autostart()  # someone else drives the lifecycle now
            return
        self._autostart()

    def _stop_autostart(self) -> None:
        if self._autostart_timer is not None:
            self.destroy_timer(self._autostart_timer)
            self._autostart_timer = None

    @transition
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.values = read_all(self, PARAMS)
            settings = settings_from(self.values)
        except ParameterError as exc:
            return self._configure_failed(str(exc))
        ports = [port for port in (settings.hardware.port, settings.hardware.vacuum_port) if port]
        for port in ports:
            if problem := port_problem(port):
                return self._configure_failed(problem)
        self._log(self._causes.clear("configure", steady_now(), "configure succeeded"))
        self._configure_problem = ""
        self._causes.reminder_s = self.values["log_reminder_s"]
        self._design = Design(alpha_deg=self.values["arm_taper_deg"])
        self.get_logger().info(f"opening {', '.join(ports)}")
        try:
            hardware = GripperHardware(
                settings.hardware,
                transports_for(settings),
                self._on_sample,
                self._on_event,
                self._on_link,
                steady_now,
            )
        except (ValueError, OSError, RuntimeError) as exc:
            return self._configure_failed(str(exc))
        self.hardware = hardware
        self._restart_window(steady_now())
        self._pubs = {
            line: self.create_lifecycle_publisher(
                FluidPressure, f"{line.value}_pressure", qos_profile_sensor_data
            )
            for line in Line
        }
        self._shape_pub = self.create_lifecycle_publisher(Marker, "arm_shape", 1)
        self.hardware.start()
        return SUCCESS

    def _configure_failed(self, why: str) -> TransitionCallbackReturn:
        self._configure_problem = f"configure failed: {why}"
        self._log(self._causes.report("configure", f"configure failed: {why}", steady_now()))
        return FAILURE

    @transition
    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = True
        self._start_activity_timers()
        self.get_logger().info("active: commanding and publishing")
        return super().on_activate(state)

    @transition
    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        self._stop_activity_timers()
        super().on_deactivate(state)
        if self.hardware is not None:
            vent = self.hardware.vent()  # on the wire at once; its answer is not awaited here
            if vent.done() and (exc := vent.exception()) is not None:
                # The link is down, nothing went out: on_error closes the port, and a board
                # that no longer hears the host vents by its own watchdog.
                self._error_cause = f"deactivate could not vent: {exc}"
                return ERROR
            vent.add_done_callback(self._report_vent("deactivate"))
        self.get_logger().info("inactive: vent sent, port open")
        return SUCCESS

    def _report_vent(self, why: str) -> Callable[[ConcurrentFuture[str]], None]:
        def report(future: ConcurrentFuture[str]) -> None:
            if (error := future.exception()) is not None:
                self._log(LogLine("error", f"the vent at {why} was not confirmed: {error}"))

        return report

    @transition
    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self.get_logger().info("unconfigured: port closed")
        return SUCCESS

    @transition
    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self._stop_autostart()
        if not self.finished.done():
            self.finished.set_result(True)
        self.get_logger().info("shut down: vented, port closed")
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        cause, self._error_cause = self._error_cause or f"error in state {state.label}", ""
        vented = self._vent_for_error()
        self._release()
        self._configure_problem = f"{cause}; {vented}"
        self.get_logger().error(f"{self._configure_problem}; port closed: configure to start again")
        self._publish_diagnostics()
        return SUCCESS  # to unconfigured: a new configure may recover

    def _vent_for_error(self) -> str:
        if self.hardware is None:
            return "no port was open"
        vent = self.hardware.vent()
        if vent.done() and vent.exception() is not None:
            return "not vented: the board vents by its own watchdog once the port closes"
        return "vent sent"

    def _release(self) -> None:
        """Stop commanding, vent, close the port(s), drop the lifecycle publishers."""
        self._active = False
        self._stop_activity_timers()
        self.close()
        for pub in [*self._pubs.values(), self._shape_pub]:
            if pub is not None:
                self.destroy_lifecycle_publisher(pub)
        self._pubs, self._shape_pub = {}, None

    def destroy_node(self) -> None:
        """Also free the lifecycle state machine: rclpy leaves it holding the node's handle
        until garbage collection, so a destroyed driver lingered in the graph, services and
        all, for the next driver of that name to collide with."""
        super().destroy_node()
        machine = getattr(self, "_state_machine", None)
        if machine is not None:
            machine.destroy_when_not_in_use()

    @property
    def sim_boards(self) -> list[PtyBoardRunner]:
        """The simulated boards this driver started (port 'sim'), for tests and demos."""
        transports = self.hardware.transports if self.hardware is not None else None
        sims = transports.find(SimBoards) if isinstance(transports, PortRouter) else None
        return sims.runners if isinstance(sims, SimBoards) else []

    def close(self) -> None:
        """Vent and release the port(s); safe to call more than once."""
        hardware, self.hardware = self.hardware, None
        self._active = False
        if hardware is not None:
            hardware.stop()

    def _start_activity_timers(self) -> None:
        self._stop_activity_timers()
        clock = steady_clock()
        period = 1.0 / self.values["control_rate_hz"]
        self._activity_timers.append(self.create_timer(period, self._control_step, clock=clock))
        if self.values["shape_rate_hz"] > 0:
            period = 1.0 / self.values["shape_rate_hz"]
            self._activity_timers.append(
                self.create_timer(period, self._publish_shape, clock=clock)
            )

    def _stop_activity_timers(self) -> None:
        for timer in self._activity_timers:
            self.destroy_timer(timer)
        self._activity_timers.clear()

    # --- parameters ---------------------------------------------------------------------------

    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Refuse, with the reason, a value out of range or one that cannot apply now."""
        configured_as = "" if self.hardware is None else self.state_label
        why = parameter_refusal(self.values, {p.name: p.value for p in params}, configured_as)
        return SetParametersResult(successful=not why, reason=why)

    def _apply_parameters(self, params: list[Parameter]) -> None:
        changed = {p.name for p in params if p.name in SPECS}
        for name in changed:
            self.values[name] = coerce(SPECS[name], self.get_parameter(name).value)
        self._causes.reminder_s = self.values["log_reminder_s"]
        hw = self.hardware
        if hw is not None and "max_inflation_kpa" in changed:
            hw.lower_max_inflation(self.values["max_inflation_kpa"])
        if self._active and changed & {"control_rate_hz", "shape_rate_hz"}:
            self._start_activity_timers()

    # --- ROS callbacks ----------------------------------------------------------------------

    def _control_step(self) -> None:
        if self.hardware is not None:
            self.hardware.control_step(steady_now())

    def _on_setpoint(self, msg: Float64) -> None:
        hw = self.hardware
        now = steady_now()
        received = f"inflation_setpoint {msg.data!r} Pa"
        if hw is None or not self._active:
            why = f"{received} ignored: the driver is {self.state_label}"
            self._log(self._causes.report("setpoint", "inactive", now, "warn", why))
            return
        try:
            hw.set_inflation_target(msg.data / 1000.0)
        except (EnvelopeError, DeviceError) as exc:
            hw.refuse(f"{received}: {exc}")
            kind = type(exc).__name__
            self._log(
                self._causes.report("setpoint", kind, now, "warn", f"refused {received}: {exc}")
            )
            self._publish_state()
            return
        self._log(self._causes.clear("setpoint", now, "setpoints accepted again"))

    # Services answer asynchronously: the callback awaits the board's answer as a coroutine,
    # so the single-threaded executor keeps publishing and serving meanwhile.

    async def _on_set_vacuum(
        self, request: SetBool.Request, response: SetBool.Response
    ) -> SetBool.Response:
        return await self._serve(response, lambda hw: hw.set_vacuum(request.data))

    async def _on_vent(
        self, _request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        # Venting is always safe: allowed while inactive too, as long as the port is open.
        return await self._serve(response, lambda hw: hw.vent(), needs_active=False)

    async def _on_clear_faults(
        self, _request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        return await self._serve(
            response, lambda hw: then(hw.clear_faults(), lambda names: f"cleared: {names}")
        )

    async def _serve(
        self,
        response: SetBool.Response | Trigger.Response,
        action: Callable[[GripperHardware], ConcurrentFuture[str]],
        needs_active: bool = True,
    ) -> SetBool.Response | Trigger.Response:
        """Answer a service: refused (saying the state) unless active, else the action's text
        or its error, once the board has answered."""
        hw = self.hardware
        if hw is None or (needs_active and not self._active):
            response.success = False
            response.message = (
                f"driver is {self.state_label}: "
                f"{'configure and ' if hw is None else ''}activate it first"
            )
            return response
        try:
            response.message = await self._answer(action(hw))
            response.success = True
        except DeviceError as exc:
            response.success, response.message = False, str(exc)
        return response

    async def _answer(self, future: ConcurrentFuture[str]) -> str:
        """Await a future completed on an I/O thread, waking the executor when it is."""
        done: Future[None] = Future()

        def finished(_f: ConcurrentFuture[str]) -> None:
            done.set_result(None)
            with contextlib.suppress(Exception):  # the node may be gone by then
                self._wake.trigger()

        future.add_done_callback(finished)
        await done
        return future.result()

    # --- from the I/O threads ---------------------------------------------------------------

    def _on_sample(self, sample: Sample) -> None:
        self._window.count(sample.line)  # what the board sends, active or not
        pub = self._pubs.get(sample.line)
        if not self._active or pub is None or not self.context.ok():
            return  # inactive, or rclpy is shutting down under the I/O thread
        msg = FluidPressure()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = frame_id(self.values["frame_id"], self.get_namespace())
        msg.fluid_pressure = self.values["ambient_pressure_pa"] + sample.kpa * 1000.0
        msg.variance = self.values["pressure_variance_pa2"]
        pub.publish(msg)
        self._publish_state()  # a fault appears or clears with a frame

    def _on_event(self, severity: str, message: str) -> None:
        # Identical repeats (a setpoint not sent at the control rate) are counted, not logged.
        self._log(self._causes.report(f"event {severity}", message, steady_now(), severity))
        if self.context.ok():
            self._publish_state()

    def _on_link(self, port: str, state: LinkState, message: str) -> None:
        key, now = f"link {port}", steady_now()
        if state is LinkState.DISCONNECTED:
            self._log(self._causes.report(key, message, now))
        elif state is LinkState.CONNECTED:
            cleared = self._causes.clear(key, now, message)
            self._log(cleared or LogLine("info", message))
            self._restart_window(now)
        if state is not LinkState.CONNECTING and self.context.ok():
            self._publish_diagnostics()  # a lost link is news now, not at the next 1 Hz tick

    def _log(self, line: LogLine | None) -> None:
        if line is None:
            return
        # rclpy fixes a call site's severity at its first call: one call site per severity.
        log = self.get_logger()
        with self._log_lock:
            if line.level == "info":
                log.info(line.text)
            elif line.level == "warn":
                log.warning(line.text)
            else:
                log.error(line.text)

    def _publish_shape(self) -> None:
        """The arm's bent inner line for RViz, from the measured inflation (model level 3)."""
        hw, pub = self.hardware, self._shape_pub
        sample = hw.last.get(Line.INFLATION) if hw is not None and self._active else None
        if sample is None or pub is None:
            return
        try:
            marker = arm_marker(self._design, sample.kpa)
        except ModelError as exc:
            self._log(self._causes.report("shape", f"no bend shape: {exc}", steady_now(), "warn"))
            return
        marker.header.stamp = self.get_clock().now().to_msg()
        marker.header.frame_id = frame_id(self.values["frame_id"], self.get_namespace())
        pub.publish(marker)

    # --- diagnostics ------------------------------------------------------------------------

    def _restart_window(self, now: float) -> None:
        hw = self.hardware
        self._window.restart(now, hw.refused_setpoints if hw is not None else 0)

    def _tick_diagnostics(self) -> None:
        """1 Hz: close the counting window and report."""
        now = steady_now()
        self._warn_if_no_clock(now)
        hw = self.hardware
        self._window.close(now, hw.refused_setpoints if hw is not None else 0)
        self._publish_diagnostics()

    def _publish_state(self, force: bool = False) -> None:
        """driver_state (nodes/driver_state.py): on every change, and when forced (1 Hz)."""
        hw = self.hardware
        state = hw.state() if hw is not None else None
        key = (state, self._active)
        with self._state_lock:
            if key == self._last_state and not force:
                return
            self._last_state = key
            ports = ", ".join(c.port for c in hw.unique_clients) if hw is not None else ""
            self._state_pub.publish(driver_state.state_message(state, ports, self._active))

    def _publish_diagnostics(self) -> None:
        self._publish_state(force=True)
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        name, values, hw = self.get_fully_qualified_name(), self.values, self.hardware
        if hw is None:
            retry = values["reconnect_period_s"] if self._autostart_timer else None
            failed = self._causes.count("configure")
            problem = self._configure_problem
            array.status = [unconfigured_status(name, values["port"], problem, failed, retry)]
        else:
            array.status = [
                link_status(name, link, self._causes, values["reconnect_period_s"])
                for link in hw.link_report()
            ]
            array.status.append(
                pressures_status(
                    name, values["port"], hw, self._window.period, values["publish_rate_hz"]
                )
            )
        self._diag_pub.publish(array)

    def _warn_if_no_clock(self, now: float) -> None:
        """use_sim_time with no /clock yet: stamps are 0 (the hardware runs on regardless)."""
        clock = self.get_clock()
        if clock.ros_time_is_active and clock.now().nanoseconds == 0:
            text = "use_sim_time is true and no /clock has arrived: message stamps are 0"
            self._log(self._causes.report("clock", text, now, "warn"))
        else:
            self._log(self._causes.clear("clock", now, "/clock arrived"))


def main() -> int:
    return run_node(DriverNode)


if __name__ == "__main__":
    raise SystemExit(main())
