"""driver_node: the gripper's hardware abstraction as a managed (lifecycle) ROS 2 node.

Wiring only: GripperHardware (octogripper_ros.hardware) does the work. This module holds the
lifecycle, the parameters' live changes and the setpoint input; the outputs (streams, state,
diagnostics) are nodes/driver_outputs.py, the services nodes/driver_services.py.

Interface (names relative, so a namespace separates two grippers):
  publishes  inflation_pressure, vacuum_pressure  sensor_msgs/FluidPressure, Pa absolute
             arm_shape                            visualization_msgs/Marker
             driver_state                         diagnostic_msgs/DiagnosticStatus, latched:
                                                  link, faults, refusals (nodes/driver_state.py)
             /diagnostics                         diagnostic_msgs/DiagnosticArray, 1 Hz
  subscribes inflation_setpoint                   std_msgs/Float64, Pa gauge (0 .. max)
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

import threading
from collections.abc import Callable
from concurrent.futures import Future as ConcurrentFuture
from functools import wraps
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.task import Future
from rclpy.timer import Timer
from std_msgs.msg import Float64

from ..driver_settings import transports_for
from ..hardware import GripperHardware
from ..link import LinkDown, LinkError, LinkState
from ..parameters import coerce
from ..reporting import CauseLog, LogLine
from ..safety import EnvelopeError
from ..settings import SettingsError
from .common import (
    check_no_unknown_parameters,
    declare_all,
    read_all,
    run_node,
    steady_clock,
    steady_now,
)
from .driver_outputs import DriverOutputs
from .driver_params import PARAMS, SPECS, parameter_refusal, port_problem, settings_from
from .driver_services import DriverServices
from .lifecycle_machine import LifecycleMachine

__all__ = ["PARAMS", "DriverNode", "main", "settings_from"]

SUCCESS, FAILURE, ERROR = (
    TransitionCallbackReturn.SUCCESS,
    TransitionCallbackReturn.FAILURE,
    TransitionCallbackReturn.ERROR,
)


Transition = Callable[["DriverNode", LifecycleState], TransitionCallbackReturn]
# How long a driver that ends waits for the board to confirm its last VENT (it says which).
STOP_CONFIRM_S = 0.5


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
        self._lifecycle = LifecycleMachine(self)  # first: destroy_node frees it
        self.values = declare_all(self, PARAMS)
        check_no_unknown_parameters(self, PARAMS)
        settings_from(self.values)  # a bad start-up configuration stops the node here
        self.finished = Future()  # done at shutdown: run_node then ends the process
        self.hardware: GripperHardware | None = None
        self._error_cause = ""
        # Why the driver is unconfigured: a configure that failed, or the error that closed the
        # port ('' = not known to fail).
        self.unconfigured_cause = ""
        self._activity_timers: list[Timer] = []  # not `_timers`: rclpy's Node owns that name
        self.causes = CauseLog(self.values["log_reminder_s"])
        self._log_lock = threading.Lock()
        self.outputs = DriverOutputs(self, self)
        self.create_subscription(Float64, "inflation_setpoint", self._on_setpoint, 10)
        self._service_calls = DriverServices(self, self)  # not `services`: rclpy Node owns that
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.create_timer(1.0, self.outputs.tick, clock=steady_clock())
        self._autostart_timer: Timer | None = None
        if self.values["autostart"]:
            self._autostart()

    # --- lifecycle ---------------------------------------------------------------------------

    @property
    def lifecycle_state(self) -> str:
        """rclpy's own word for the lifecycle state, what `ros2 lifecycle get` says:
        'unconfigured', 'inactive', 'active', 'finalized' (or a transition's, while in one)."""
        return self._lifecycle.state

    @property
    def active(self) -> bool:
        """Commanding and publishing: lifecycle 'active', with the port(s) open (end() closes
        them before the lifecycle shuts down)."""
        return self.hardware is not None and self.lifecycle_state == "active"

    @property
    def reported_state(self) -> str:
        """The state users are told: the lifecycle's, but 'unconfigured' while no port is
        open in a state that has one (end() and close() close it outside the lifecycle)."""
        state = self.lifecycle_state
        if self.hardware is None and state in ("inactive", "active"):
            return "unconfigured"
        return state

    @property
    def retrying(self) -> bool:
        """Autostart is retrying a configure that failed."""
        return self._autostart_timer is not None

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
        if self.lifecycle_state != "unconfigured":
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
        except SettingsError as exc:
            return self._configure_failed(str(exc))
        ports = [port for port in (settings.hardware.port, settings.hardware.vacuum_port) if port]
        for port in ports:
            if problem := port_problem(port):
                return self._configure_failed(problem)
        self.log(self.causes.clear("configure", steady_now(), "configure succeeded"))
        self.unconfigured_cause = ""
        self.causes.reminder_s = self.values["log_reminder_s"]
        self.get_logger().info(f"opening {', '.join(ports)}")
        try:
            hardware = GripperHardware(
                settings.hardware,
                transports_for(settings),
                self.outputs.sample,
                self._on_event,
                self._on_link,
                steady_now,
            )
        except (ValueError, OSError, RuntimeError) as exc:
            return self._configure_failed(str(exc))
        self.hardware = hardware
        self.outputs.open()
        self.hardware.start()
        return SUCCESS

    def _configure_failed(self, why: str) -> TransitionCallbackReturn:
        self.unconfigured_cause = f"configure failed: {why}"
        self.log(self.causes.report("configure", f"configure failed: {why}", steady_now()))
        return FAILURE

    @transition
    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.hardware is not None:
            self.hardware.start_commanding()
        self._start_activity_timers()
        self.get_logger().info("active: commanding and publishing")
        return super().on_activate(state)

    @transition
    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._stop_activity_timers()
        super().on_deactivate(state)
        if self.hardware is not None:
            # Nothing but VENT and LIM from now on; the VENT is on the wire at once, its answer
            # is not awaited here.
            vent = self.hardware.stop_commanding()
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
                self.log(LogLine("error", f"the vent at {why} was not confirmed: {error}"))

        return report

    @transition
    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        vented = self._release()
        self.get_logger().info(f"unconfigured: {vented}, port closed")
        return SUCCESS

    @transition
    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        # The process ends next: worth waiting a moment to say whether the board vented.
        vented = self._release(confirm_s=STOP_CONFIRM_S)
        self._stop_autostart()
        if not self.finished.done():
            self.finished.set_result(True)
        self.get_logger().info(f"shut down: {vented}, port closed")
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        cause, self._error_cause = self._error_cause or f"error in state {state.label}", ""
        vented = self._vent_for_error()
        self._release()
        self.unconfigured_cause = f"{cause}; {vented}"
        self.get_logger().error(f"{self.unconfigured_cause}; port closed: configure to start again")
        self.outputs.diagnostics()
        return SUCCESS  # to unconfigured: a new configure may recover

    def _vent_for_error(self) -> str:
        if self.hardware is None:
            return "no port was open"
        vent = self.hardware.stop_commanding()
        if vent.done() and vent.exception() is not None:
            return "not vented: the board vents by its own watchdog once the port closes"
        return "vent sent"

    def _release(self, confirm_s: float = 0.0) -> str:
        """Stop commanding, vent, close the port(s), drop the lifecycle publishers; say what
        became of the vent."""
        self._stop_activity_timers()
        vented = self.close(confirm_s)
        self.outputs.close()
        return vented

    def destroy_node(self) -> None:
        """Also free the lifecycle state machine: rclpy leaves it holding the node's handle
        until garbage collection, so a destroyed driver lingered in the graph, services and
        all, for the next driver of that name to collide with."""
        super().destroy_node()
        self._lifecycle.free()

    def halt(self, why: str) -> None:
        """From a signal's thread, before the executor gets to end(): stop commanding and put
        a VENT on the wire now (both thread-safe), so a busy executor cannot delay it."""
        hardware = self.hardware
        if hardware is not None:
            hardware.stop_commanding()

    def end(self, why: str) -> None:
        """The process ends (`why`: SIGINT, SIGTERM, an exception...): vent, wait a moment for
        the board to confirm, close the port(s), and log what happened while /rosout still
        carries it. run_node calls it before the ROS context goes."""
        self._stop_autostart()
        if self.hardware is None:
            return
        vented = self._release(confirm_s=STOP_CONFIRM_S)
        self.get_logger().info(f"stopping on {why}: {vented}, port closed")

    def close(self, confirm_s: float = 0.0) -> str:
        """Vent and release the port(s); say what became of the vent (with `confirm_s`, after
        waiting that long for the board's answer). Safe to call more than once."""
        hardware, self.hardware = self.hardware, None
        if hardware is None:
            return "no port open"
        return hardware.stop(confirm_s)

    def _start_activity_timers(self) -> None:
        self._stop_activity_timers()
        clock = steady_clock()
        period = 1.0 / self.values["control_rate_hz"]
        self._activity_timers.append(self.create_timer(period, self._control_step, clock=clock))
        if self.values["shape_rate_hz"] > 0:
            period = 1.0 / self.values["shape_rate_hz"]
            self._activity_timers.append(self.create_timer(period, self.outputs.shape, clock=clock))

    def _stop_activity_timers(self) -> None:
        for timer in self._activity_timers:
            self.destroy_timer(timer)
        self._activity_timers.clear()

    # --- parameters ---------------------------------------------------------------------------

    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Refuse, with the reason, a value out of range or one that cannot apply now."""
        configured_as = "" if self.hardware is None else self.lifecycle_state
        why = parameter_refusal(self.values, {p.name: p.value for p in params}, configured_as)
        return SetParametersResult(successful=not why, reason=why)

    def _apply_parameters(self, params: list[Parameter]) -> None:
        changed = {p.name for p in params if p.name in SPECS}
        for name in changed:
            self.values[name] = coerce(SPECS[name], self.get_parameter(name).value)
        self.causes.reminder_s = self.values["log_reminder_s"]
        hw = self.hardware
        if hw is not None and "max_inflation_kpa" in changed:
            lowered = hw.lower_max_inflation(self.values["max_inflation_kpa"])
            lowered.add_done_callback(self._report_lowered)
        if self.active and changed & {"control_rate_hz", "shape_rate_hz"}:
            self._start_activity_timers()

    def _report_lowered(self, future: ConcurrentFuture[str]) -> None:
        # A link that is down sends the new limit with its next handshake: not an error.
        if (error := future.exception()) is not None and not isinstance(error, LinkDown):
            text = f"the board did not take the lowered max_inflation_kpa: {error}"
            self.log(LogLine("error", text))

    # --- ROS callbacks ----------------------------------------------------------------------

    def _control_step(self) -> None:
        if self.hardware is not None:
            self.hardware.control_step(steady_now())

    def _on_setpoint(self, msg: Float64) -> None:
        hw = self.hardware
        now = steady_now()
        received = f"inflation_setpoint {msg.data!r} Pa"
        if hw is None or not self.active:
            state = self.reported_state
            why = f"{received} ignored: the driver is {state}"
            self.log(self.causes.report("setpoint", state, now, "warn", why))
            return
        try:
            hw.set_inflation_target(msg.data / 1000.0)
        except (EnvelopeError, LinkError) as exc:
            hw.refuse(f"{received}: {exc}")
            kind = type(exc).__name__
            self.log(
                self.causes.report("setpoint", kind, now, "warn", f"refused {received}: {exc}")
            )
            self.outputs.state()
            return
        self.log(self.causes.clear("setpoint", now, "setpoints accepted again"))

    # --- from the I/O threads ---------------------------------------------------------------

    def _on_event(self, severity: str, message: str) -> None:
        # Identical repeats (a setpoint not sent at the control rate) are counted, not logged.
        self.log(self.causes.report(f"event {severity}", message, steady_now(), severity))
        if self.context.ok():
            self.outputs.state()

    def _on_link(self, port: str, state: LinkState, message: str) -> None:
        key, now = f"link {port}", steady_now()
        if state is LinkState.DISCONNECTED:
            self.log(self.causes.report(key, message, now))
        elif state is LinkState.CONNECTED:
            cleared = self.causes.clear(key, now, message)
            self.log(cleared or LogLine("info", message))
            self.outputs.restart_window(now)
        if state is not LinkState.CONNECTING and self.context.ok():
            self.outputs.diagnostics()  # a lost link is news now, not at the next 1 Hz tick

    def log(self, line: LogLine | None) -> None:
        """Log a line a CauseLog let through (None: a repeat it counted instead)."""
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


def main() -> int:
    return run_node(DriverNode)


if __name__ == "__main__":
    raise SystemExit(main())
