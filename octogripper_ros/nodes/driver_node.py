"""driver_node: the gripper's hardware abstraction as a managed (lifecycle) ROS 2 node.

Wiring only: GripperHardware (octogripper_ros.hardware) does the work.

Interface (names relative, so a namespace separates two grippers):
  publishes  inflation_pressure, vacuum_pressure  sensor_msgs/FluidPressure, Pa absolute
             /diagnostics                         diagnostic_msgs/DiagnosticArray, 1 Hz
  subscribes inflation_setpoint                   std_msgs/Float64, Pa gauge (0 .. max)
  services   set_vacuum (std_srvs/SetBool), vent, clear_faults (std_srvs/Trigger)
Lifecycle: configure opens the port(s), activate starts commanding and publishing, deactivate
vents. With autostart (default) the node configures and activates itself.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable
from concurrent.futures import Future

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import qos_profile_sensor_data
from rclpy.task import Future as RclpyFuture
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import Marker

from .. import protocol as p
from ..driver_settings import SettingsError, driver_settings, transports_for
from ..futures import then
from ..hardware import GripperHardware, HardwareSettings, Line, Sample
from ..link import DeviceError, LinkSettings
from ..model.errors import ModelError
from ..model.geometry import Design
from ..model.tables import bend, max_pressure_kpa
from ..safety import HARD_CAP_INFLATION_KPA, EnvelopeError, SafetyEnvelope
from ..sim.factory import SimBoards, SimSettings
from ..sim.grippers import FILL_TIME_S
from ..sim.pty_runner import PtyBoardRunner
from ..transport import PortRouter
from . import driver_state
from .common import Param, ParameterError, declare_all, run_node

# Defaults come from the settings dataclasses: one place, checked against config/driver.yaml.
LINK, ENVELOPE, HARDWARE, SIM = LinkSettings(), SafetyEnvelope(), HardwareSettings(), SimSettings()
PARAMS = [
    Param("port", HARDWARE.port, "serial port of the board with the regulator ('sim' = simulated)"),
    Param(
        "vacuum_port",
        HARDWARE.vacuum_port,
        "serial port of a separate vacuum board ('' = same as port)",
    ),
    Param("baud", LINK.baud, "serial baud rate", 1200, 4_000_000),
    Param(
        "publish_rate_hz", LINK.publish_rate_hz, "pressure telemetry and publish rate", 1.0, 2000.0
    ),
    Param("control_rate_hz", 50.0, "rate of the setpoint ramp and dwell check", 5.0, 500.0),
    Param(
        "max_inflation_kpa",
        ENVELOPE.max_inflation_kpa,
        "largest inflation setpoint accepted, kPa gauge",
        1.0,
        HARD_CAP_INFLATION_KPA,
    ),
    # Ranges end at the reference firmware's own ceilings: a board refuses a looser LIM.
    Param(
        "ramp_kpa_per_s",
        ENVELOPE.ramp_kpa_per_s,
        "fastest rise of the inflation setpoint",
        1.0,
        5000.0,
    ),
    Param(
        "max_dwell_s", ENVELOPE.max_dwell_s, "longest time the arm may stay inflated", 1.0, 120.0
    ),
    Param(
        "vacuum_level_kpa",
        HARDWARE.vacuum_level_kpa,
        "vacuum commanded by set_vacuum true, kPa gauge",
        ENVELOPE.min_vacuum_kpa,  # the board's floor: deeper is refused on the wire
        -5.0,
    ),
    Param(
        "watchdog_timeout_ms",
        HARDWARE.watchdog_timeout_ms,
        "board vents if the host is silent this long",
        50.0,
        10000.0,
    ),
    Param("heartbeat_period_s", LINK.heartbeat_period_s, "host heartbeat period", 0.01, 2.0),
    Param("ack_timeout_s", LINK.ack_timeout_s, "time to wait for each answer", 0.005, 5.0),
    Param("retries", LINK.retries, "resends of an unanswered request", 0, 10),
    Param(
        "reconnect_period_s",
        LINK.reconnect_period_s,
        "pause between attempts to re-open a lost port",
        0.05,
        30.0,
    ),
    Param(
        "board_model_prefix",
        LINK.board_model_prefix,
        "expected start of the board's identify answer",
    ),
    Param(
        "ambient_pressure_pa",
        101325.0,
        "added to gauge readings to publish absolute Pa",
        50000.0,
        120000.0,
    ),
    Param("pressure_variance_pa2", 9.0e4, "variance reported with each reading", 0.0, 1.0e8),
    Param("frame_id", "octogripper", "frame_id of published messages"),
    Param("autostart", True, "configure and activate at start-up"),
    Param("sim_scene", SIM.scene, "scene of the simulated board (name in config/scenes or path)"),
    Param(
        "sim_gripper", SIM.gripper, "gripper the simulated board plays", choices=tuple(FILL_TIME_S)
    ),
    Param("sim_noise_kpa", SIM.noise_kpa, "simulated sensor noise (standard deviation)", 0.0, 10.0),
    Param(
        "sim_link_path",
        SIM.link_path,
        "where the simulated board's pty appears ('' = temporary path)",
    ),
    Param("arm_taper_deg", 4.5, "taper angle of the arm, for the bend shape marker", 0.5, 20.0),
    Param("shape_rate_hz", 10.0, "rate of the arm_shape marker (0 = off)", 0.0, 50.0),
    Param("sim_seed", SIM.seed, "seed of the simulated sensor noise (-1 = random)", -1, 2**31 - 1),
    Param(
        "sim_leak_per_s",
        SIM.leak_per_s,
        "simulated inflation leak, share of pressure lost per s",
        0.0,
        10.0,
    ),
]


class DriverNode(LifecycleNode):
    def __init__(self, name: str = "octogripper_driver", **kwargs: object) -> None:
        super().__init__(name, **kwargs)
        self.values = declare_all(self, PARAMS)
        try:
            self.settings = driver_settings(self.values)  # fail before touching any port
        except SettingsError as exc:
            raise ParameterError(str(exc)) from exc
        self.hardware: GripperHardware | None = None
        self._active = False
        self._timers: list = []
        self._samples_since_diag = {Line.INFLATION: 0, Line.VACUUM: 0}
        self._last_diag_time = self.get_clock().now()
        self._count_lock = threading.Lock()
        self._pubs = {
            Line.INFLATION: self.create_lifecycle_publisher(
                FluidPressure, "inflation_pressure", qos_profile_sensor_data
            ),
            Line.VACUUM: self.create_lifecycle_publisher(
                FluidPressure, "vacuum_pressure", qos_profile_sensor_data
            ),
        }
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
        self.create_timer(1.0, self._publish_diagnostics)
        self._design = Design(alpha_deg=self.values["arm_taper_deg"])
        self._shape_pub = self.create_publisher(Marker, "arm_shape", 1)
        if self.values["shape_rate_hz"] > 0:
            self.create_timer(1.0 / self.values["shape_rate_hz"], self._publish_shape)
        if self.values["autostart"]:
            self.trigger_configure()
            self.trigger_activate()

    # --- lifecycle ---------------------------------------------------------------------------

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.hardware = GripperHardware(
                self.settings.hardware,
                transports_for(self.settings),
                self._on_sample,
                self._on_event,
            )
        except (ValueError, OSError, RuntimeError) as exc:
            self.get_logger().error(f"configure failed: {exc}")
            return TransitionCallbackReturn.FAILURE
        self.hardware.start()
        ports = ", ".join(c.port for c in self.hardware.unique_clients)
        self.get_logger().info(f"opening {ports}")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = True
        period = 1.0 / self.values["control_rate_hz"]
        self._timers.append(self.create_timer(period, self._control_step))
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        for timer in self._timers:
            self.destroy_timer(timer)
        self._timers.clear()
        self._vent_quietly("deactivated")
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.close()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.close()
        return TransitionCallbackReturn.SUCCESS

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

    # --- ROS callbacks ----------------------------------------------------------------------

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _control_step(self) -> None:
        if self.hardware is not None:
            self.hardware.control_step(self._now_s())

    def _on_setpoint(self, msg: Float64) -> None:
        hw = self.hardware
        kpa = msg.data / 1000.0
        if hw is None or not self._active:
            self.get_logger().warning("inflation setpoint ignored: driver is not active")
            return
        try:
            hw.set_inflation_target(kpa)
        except (EnvelopeError, DeviceError) as exc:
            hw.refuse(str(exc))
            self.get_logger().warning(f"setpoint refused: {exc}")
            self._publish_state()

    # Services answer asynchronously: the callback awaits the board's answer as a coroutine,
    # so the single-threaded executor keeps publishing and serving meanwhile.

    async def _on_set_vacuum(self, request: SetBool.Request, response: SetBool.Response):
        return await self._serve(response, lambda hw: hw.set_vacuum(request.data))

    async def _on_vent(self, _request: Trigger.Request, response: Trigger.Response):
        return await self._serve(response, lambda hw: hw.vent())

    async def _on_clear_faults(self, _request: Trigger.Request, response: Trigger.Response):
        return await self._serve(
            response, lambda hw: then(hw.clear_faults(), lambda names: f"cleared: {names}")
        )

    async def _serve(self, response, action: Callable[[GripperHardware], Future[str]]):
        """Answer a service: refused while inactive, else the action's text or its error."""
        if self.hardware is None or not self._active:
            response.success, response.message = False, "driver is not active"
            return response
        try:
            response.message = await self._answer(action(self.hardware))
            response.success = True
        except DeviceError as exc:
            response.success, response.message = False, str(exc)
        return response

    async def _answer(self, future: Future[str]) -> str:
        """Await a future completed on an I/O thread, waking the executor when it is."""
        done: RclpyFuture[None] = RclpyFuture()

        def finished(_f: Future[str]) -> None:
            done.set_result(None)
            with contextlib.suppress(Exception):  # the node may be gone by then
                self._wake.trigger()

        future.add_done_callback(finished)
        await done
        return future.result()

    def _vent_quietly(self, why: str) -> None:
        if self.hardware is None:
            return

        def report(future: Future[str]) -> None:
            if (error := future.exception()) is not None:
                self.get_logger().warning(f"vent on {why} failed: {error}")

        self.hardware.vent().add_done_callback(report)

    # --- from the I/O threads ---------------------------------------------------------------

    def _on_sample(self, sample: Sample) -> None:
        if not self._active or not self.context.ok():
            return  # inactive, or rclpy is shutting down under the I/O thread
        msg = FluidPressure()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.values["frame_id"]
        msg.fluid_pressure = self.values["ambient_pressure_pa"] + sample.kpa * 1000.0
        msg.variance = self.values["pressure_variance_pa2"]
        self._pubs[sample.line].publish(msg)
        self._publish_state()  # a fault appears or clears with a frame
        with self._count_lock:
            self._samples_since_diag[sample.line] += 1

    def _on_event(self, severity: str, message: str) -> None:
        # rclpy fixes a call site's severity at its first call: one call site per severity.
        log = self.get_logger()
        if severity == "info":
            log.info(message)
        elif severity == "warn":
            log.warning(message)
        else:
            log.error(message)
        if self.context.ok():
            self._publish_state()
        if severity == "error" and self.context.ok():
            self._publish_diagnostics()  # a lost link is news now, not at the next 1 Hz tick

    def _publish_shape(self) -> None:
        """The arm's bent inner line for RViz, from the measured inflation (model level 3)."""
        hw = self.hardware
        sample = hw.last.get(Line.INFLATION) if hw is not None and self._active else None
        if sample is None:
            return
        kpa = min(max(sample.kpa, 0.0), max_pressure_kpa(self._design))
        try:
            shape = bend(self._design, kpa)
        except ModelError as exc:
            self.get_logger().warning(f"no bend shape at {kpa:.1f} kPa: {exc}")
            return
        marker = Marker()
        marker.header.stamp = self.get_clock().now().to_msg()
        marker.header.frame_id = self.values["frame_id"]
        marker.ns, marker.id = "arm", 0
        marker.type, marker.action = Marker.LINE_STRIP, Marker.ADD
        marker.scale.x = 0.004
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.9, 0.4, 0.3, 1.0
        marker.pose.orientation.w = 1.0
        marker.points = [
            Point(x=x / 1000.0, y=y / 1000.0, z=0.0) for x, y in shape.inner_line_xy_mm.tolist()
        ]
        self._shape_pub.publish(marker)

    # --- diagnostics ------------------------------------------------------------------------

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
        now = self.get_clock().now()
        elapsed = max(1e-3, (now - self._last_diag_time).nanoseconds * 1e-9)
        self._last_diag_time = now
        with self._count_lock:
            rates = {line: n / elapsed for line, n in self._samples_since_diag.items()}
            self._samples_since_diag = dict.fromkeys(self._samples_since_diag, 0)
        array = DiagnosticArray()
        array.header.stamp = now.to_msg()
        hw = self.hardware
        if hw is None:
            array.status.append(
                self._status(DiagnosticStatus.WARN, "link", "", "not configured", {})
            )
        else:
            for link in hw.link_report():
                ok = link["state"] == "connected"
                level = DiagnosticStatus.OK if ok else DiagnosticStatus.ERROR
                message = link["message"] if ok else f"{link['state']}: {link['message']}"
                array.status.append(self._status(level, "link", link["port"], message, link))
            array.status.append(self._envelope_status(hw, rates))
        self._diag_pub.publish(array)

    def _envelope_status(self, hw: GripperHardware, rates: dict[Line, float]) -> DiagnosticStatus:
        faults = hw.latched_faults
        level = DiagnosticStatus.ERROR if faults else DiagnosticStatus.OK
        message = "ok" if not faults else f"board faults: {p.flag_names(faults)}"
        if level == DiagnosticStatus.OK and hw.refused_setpoints:
            level, message = DiagnosticStatus.WARN, f"last refused: {hw.last_refusal}"
        values = {
            "board_faults": p.flag_names(faults),
            "inflation_target_kpa": f"{hw.inflation_target_kpa:.1f}",
            "vacuum_on": str(hw.vacuum_on),
            "refused_setpoints": str(hw.refused_setpoints),
            "last_refusal": hw.last_refusal,
            "dwell_trips": str(hw.dwell_trips),
            "inflation_rate_hz": f"{rates[Line.INFLATION]:.1f}",
            "vacuum_rate_hz": f"{rates[Line.VACUUM]:.1f}",
            "max_inflation_kpa": f"{hw.envelope.max_inflation_kpa:.1f}",
        }
        return self._status(level, "pressures", self.values["port"], message, values)

    def _status(
        self, level: bytes, part: str, hardware_id: str, message: str, values: dict[str, str]
    ) -> DiagnosticStatus:
        status = DiagnosticStatus()
        status.level = level
        status.name = f"{self.get_fully_qualified_name()}: {part}"
        status.hardware_id = hardware_id
        status.message = message
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        return status


def main() -> int:
    return run_node(DriverNode)


if __name__ == "__main__":
    raise SystemExit(main())
