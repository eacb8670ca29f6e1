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

import threading
from collections.abc import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import Marker

from .. import protocol as p
from ..device import DeviceError, LinkSettings
from ..hardware import GripperHardware, HardwareSettings, Line, Sample, SimSettings
from ..model.errors import ModelError
from ..model.geometry import Design
from ..model.tables import bend, max_pressure_kpa
from ..safety import HARD_CAP_INFLATION_KPA, EnvelopeError, SafetyEnvelope
from ..sim.grippers import FILL_TIME_S, gripper_params
from ..sim.scene import SceneError, load_scene
from .common import Param, ParameterError, declare_all, run_node

PARAMS = [
    Param("port", "sim", "serial port of the board with the regulator ('sim' = simulated)"),
    Param("vacuum_port", "", "serial port of a separate vacuum board ('' = same as port)"),
    Param("baud", 115200, "serial baud rate", 1200, 4_000_000),
    Param("publish_rate_hz", 100.0, "pressure telemetry and publish rate", 1.0, 2000.0),
    Param("control_rate_hz", 50.0, "rate of the setpoint ramp and dwell check", 5.0, 500.0),
    Param(
        "max_inflation_kpa",
        250.0,
        "largest inflation setpoint accepted, kPa gauge",
        1.0,
        HARD_CAP_INFLATION_KPA,
    ),
    # Ranges end at the reference firmware's own ceilings: a board refuses a looser LIM.
    Param("ramp_kpa_per_s", 2000.0, "fastest rise of the inflation setpoint", 1.0, 5000.0),
    Param("max_dwell_s", 120.0, "longest time the arm may stay inflated", 1.0, 120.0),
    Param("vacuum_level_kpa", -80.0, "vacuum commanded by set_vacuum true, kPa gauge", -90.0, -5.0),
    Param(
        "watchdog_timeout_ms", 500.0, "board vents if the host is silent this long", 50.0, 10000.0
    ),
    Param("heartbeat_period_s", 0.1, "host heartbeat period", 0.01, 2.0),
    Param("ack_timeout_s", 0.2, "time to wait for each answer", 0.005, 5.0),
    Param("retries", 2, "resends of an unanswered request", 0, 10),
    Param("reconnect_period_s", 0.5, "pause between attempts to re-open a lost port", 0.05, 30.0),
    Param("board_model_prefix", "octoboard", "expected start of the board's identify answer"),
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
    Param("sim_scene", "sheet", "scene of the simulated board (name in config/scenes or path)"),
    Param(
        "sim_gripper", "alpha_4_5", "gripper the simulated board plays", choices=tuple(FILL_TIME_S)
    ),
    Param("sim_noise_kpa", 0.3, "simulated sensor noise (standard deviation)", 0.0, 10.0),
    Param("sim_link_path", "", "where the simulated board's pty appears ('' = temporary path)"),
    Param("arm_taper_deg", 4.5, "taper angle of the arm, for the bend shape marker", 0.5, 20.0),
    Param("shape_rate_hz", 10.0, "rate of the arm_shape marker (0 = off)", 0.0, 50.0),
    Param("sim_seed", -1, "seed of the simulated sensor noise (-1 = random)", -1, 2**31 - 1),
    Param(
        "sim_leak_per_s", 0.0, "simulated inflation leak, share of pressure lost per s", 0.0, 10.0
    ),
]


def hardware_settings(v: dict) -> HardwareSettings:
    """Build and cross-check the hardware settings; raise ParameterError naming the culprit."""
    try:
        envelope = SafetyEnvelope(
            max_inflation_kpa=v["max_inflation_kpa"],
            min_vacuum_kpa=min(-80.0, v["vacuum_level_kpa"]),
            ramp_kpa_per_s=v["ramp_kpa_per_s"],
            max_dwell_s=v["max_dwell_s"],
        )
    except EnvelopeError as exc:
        raise ParameterError(f"parameter {exc}") from exc
    if v["heartbeat_period_s"] * 1000.0 >= v["watchdog_timeout_ms"] / 2:
        raise ParameterError(
            "parameter 'heartbeat_period_s' must be under half of 'watchdog_timeout_ms'"
        )
    if v["vacuum_port"] and v["vacuum_port"] == v["port"] and v["port"] != "sim":
        raise ParameterError("parameter 'vacuum_port' names the same port as 'port'; leave it ''")
    sim = None
    if "sim" in (v["port"], v["vacuum_port"]):
        try:
            scene = load_scene(v["sim_scene"])
        except SceneError as exc:
            raise ParameterError(f"parameter 'sim_scene': {exc}") from exc
        sim = SimSettings(
            scene, gripper_params(v["sim_gripper"]), v["sim_noise_kpa"], v["sim_link_path"]
        )
    link = LinkSettings(
        port=v["port"],
        baud=v["baud"],
        ack_timeout_s=v["ack_timeout_s"],
        retries=v["retries"],
        heartbeat_period_s=v["heartbeat_period_s"],
        reconnect_period_s=v["reconnect_period_s"],
        telemetry_hz=v["publish_rate_hz"],
        expected_model_prefix=v["board_model_prefix"],
    )
    return HardwareSettings(
        port=v["port"],
        vacuum_port=v["vacuum_port"],
        link=link,
        envelope=envelope,
        vacuum_level_kpa=v["vacuum_level_kpa"],
        watchdog_ms=v["watchdog_timeout_ms"],
        sim=sim,
    )


class DriverNode(LifecycleNode):
    def __init__(self, name: str = "octogripper_driver", **kwargs: object) -> None:
        super().__init__(name, **kwargs)
        self.values = declare_all(self, PARAMS)
        self.settings = hardware_settings(self.values)  # fail before touching any port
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
        self.create_subscription(Float64, "inflation_setpoint", self._on_setpoint, 10)
        self.create_service(SetBool, "set_vacuum", self._on_set_vacuum)
        self.create_service(Trigger, "vent", self._on_vent)
        self.create_service(Trigger, "clear_faults", self._on_clear_faults)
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
            self.hardware = GripperHardware(self.settings, self._on_sample, self._on_event)
        except (ValueError, OSError) as exc:
            self.get_logger().error(f"configure failed: {exc}")
            return TransitionCallbackReturn.FAILURE
        self.hardware.start()
        ports = ", ".join(c.settings.port for c in self.hardware.unique_clients)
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

    def _on_set_vacuum(self, request: SetBool.Request, response: SetBool.Response):
        def switch(hw: GripperHardware) -> str:
            hw.set_vacuum(request.data)
            return f"vacuum {'on' if request.data else 'off'}"

        return self._serve(response, switch)

    def _on_vent(self, _request: Trigger.Request, response: Trigger.Response):
        def vent(hw: GripperHardware) -> str:
            hw.vent()
            return "both lines vented"

        return self._serve(response, vent)

    def _on_clear_faults(self, _request: Trigger.Request, response: Trigger.Response):
        return self._serve(response, lambda hw: f"cleared: {hw.clear_faults()}")

    def _serve(self, response, action: Callable[[GripperHardware], str]):
        """Answer a service: refused while inactive, else the action's text or its error."""
        if self.hardware is None or not self._active:
            response.success, response.message = False, "driver is not active"
            return response
        try:
            response.success, response.message = True, action(self.hardware)
        except DeviceError as exc:
            response.success, response.message = False, str(exc)
        return response

    def _vent_quietly(self, why: str) -> None:
        if self.hardware is not None:
            try:
                self.hardware.vent()
            except DeviceError as exc:
                self.get_logger().warning(f"vent on {why} failed: {exc}")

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

    def _publish_diagnostics(self) -> None:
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
        faults = p.Fault(0)
        for sample in list(hw.last.values()):
            faults |= sample.faults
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
