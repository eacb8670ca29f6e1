"""driver_node's outputs: the pressure streams, arm_shape, driver_state and /diagnostics.

  inflation_pressure, vacuum_pressure  sensor_msgs/FluidPressure, Pa absolute (lifecycle:
                                       made at configure, published while active)
  arm_shape                            visualization_msgs/Marker (lifecycle, as above)
  joint_states                         sensor_msgs/JointState (lifecycle; nodes/joint_states.py)
  driver_state                         diagnostic_msgs/DiagnosticStatus, latched: link, faults,
                                       refusals (nodes/driver_state.py), on every change and 1 Hz
  /diagnostics                         diagnostic_msgs/DiagnosticArray, 1 Hz and when a link
                                       changes (nodes/driver_diagnostics.py)

Samples arrive on the I/O threads; stamps use the node's clock, the counting windows the
steady clock.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from typing import Any, Protocol

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.lifecycle import LifecycleNode
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import FluidPressure
from visualization_msgs.msg import Marker

from ..driver_report import NOT_CONFIGURED, DriverReport
from ..hardware import GripperHardware
from ..hardware_types import Line, Sample
from ..model.errors import ModelError
from ..model.geometry import Design
from ..reporting import CauseLog, LogLine
from . import driver_state
from .arm_marker import arm_marker
from .common import steady_now
from .driver_diagnostics import SampleWindow, link_status, pressures_status, unconfigured_status
from .driver_params import frame_id
from .joint_states import JointStates


class OutputSource(Protocol):
    """What the outputs read of their driver (driver_node.DriverNode is one)."""

    @property
    def hardware(self) -> GripperHardware | None: ...

    @property
    def active(self) -> bool: ...

    @property
    def retrying(self) -> bool: ...

    @property
    def unconfigured_cause(self) -> str: ...

    @property
    def values(self) -> Mapping[str, Any]: ...

    @property
    def causes(self) -> CauseLog: ...

    def log(self, line: LogLine | None) -> None: ...


class DriverOutputs:
    def __init__(self, node: LifecycleNode, driver: OutputSource) -> None:
        """Publish on `node` what `driver` says."""
        self.node, self.driver = node, driver
        self._window = SampleWindow(steady_now())
        self._pubs: dict[Line, Any] = {}
        self._shape_pub: Any = None
        self._joints = JointStates(node)
        self._design = Design(alpha_deg=driver.values["arm_taper_deg"])
        self._diag_pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._state_pub = node.create_publisher(
            DiagnosticStatus, driver_state.TOPIC, driver_state.QOS
        )
        self._state_lock = threading.Lock()
        self._last_state: DriverReport | None = None

    # --- lifecycle: the streams exist while configured ----------------------------------------

    def open(self) -> None:
        """At configure: the lifecycle publishers, the arm as configured, a fresh window."""
        node = self.node
        self._design = Design(alpha_deg=self.driver.values["arm_taper_deg"])
        self.restart_window(steady_now())
        self._pubs = {
            line: node.create_lifecycle_publisher(
                FluidPressure, f"{line.value}_pressure", qos_profile_sensor_data
            )
            for line in Line
        }
        self._shape_pub = node.create_lifecycle_publisher(Marker, "arm_shape", 1)
        self._joints.open(self._design)

    def close(self) -> None:
        for pub in [*self._pubs.values(), self._shape_pub]:
            if pub is not None:
                self.node.destroy_lifecycle_publisher(pub)
        self._pubs, self._shape_pub = {}, None
        self._joints.close()

    # --- streams --------------------------------------------------------------------------------

    def sample(self, sample: Sample) -> None:
        """From an I/O thread: every frame the board sends, counted; published while active."""
        node, values = self.node, self.driver.values
        self._window.count(sample.line)  # what the board sends, active or not
        pub = self._pubs.get(sample.line)
        if not self.driver.active or pub is None or not node.context.ok():
            return  # inactive, or rclpy is shutting down under the I/O thread
        msg = FluidPressure()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.header.frame_id = self._frame_id()
        msg.fluid_pressure = values["ambient_pressure_pa"] + sample.kpa * 1000.0
        msg.variance = values["pressure_variance_pa2"]
        pub.publish(msg)
        if sample.line is Line.INFLATION:
            self._joints.publish(sample.kpa, msg.header, values["wrap_kpa"])
        self.state()  # a fault appears or clears with a frame

    def shape(self) -> None:
        """The arm's bent inner line for RViz, from the measured inflation (model level 3)."""
        driver = self.driver
        hw, pub = driver.hardware, self._shape_pub
        sample = hw.last_sample(Line.INFLATION) if hw is not None and driver.active else None
        if sample is None or pub is None:
            return
        try:
            marker = arm_marker(self._design, sample.kpa)
        except ModelError as exc:
            text = f"no bend shape: {exc}"
            driver.log(driver.causes.report("shape", text, steady_now(), "warn"))
            return
        marker.header.stamp = self.node.get_clock().now().to_msg()
        marker.header.frame_id = self._frame_id()
        pub.publish(marker)

    def _frame_id(self) -> str:
        return frame_id(self.driver.values["frame_id"], self.node.get_namespace())

    # --- state and diagnostics ------------------------------------------------------------------

    def restart_window(self, now: float) -> None:
        hw = self.driver.hardware
        self._window.restart(now, hw.refused_setpoints if hw is not None else 0)

    def tick(self) -> None:
        """1 Hz: close the counting window and report."""
        now = steady_now()
        self._warn_if_no_clock(now)
        hw = self.driver.hardware
        self._window.close(now, hw.refused_setpoints if hw is not None else 0)
        self.diagnostics()

    def state(self, force: bool = False) -> None:
        """driver_state (nodes/driver_state.py): on every change, and when forced (1 Hz)."""
        hw = self.driver.hardware
        report = DriverReport(hw.state() if hw is not None else NOT_CONFIGURED, self.driver.active)
        with self._state_lock:
            if report == self._last_state and not force:
                return
            self._last_state = report
            ports = ", ".join(c.port for c in hw.unique_clients) if hw is not None else ""
            self._state_pub.publish(driver_state.write(report, ports))

    def diagnostics(self) -> None:
        self.state(force=True)
        node, driver = self.node, self.driver
        array = DiagnosticArray()
        array.header.stamp = node.get_clock().now().to_msg()
        name, values, hw = node.get_fully_qualified_name(), driver.values, driver.hardware
        if hw is None:
            retry = values["reconnect_period_s"] if driver.retrying else None
            failed = driver.causes.count("configure")
            cause = driver.unconfigured_cause
            array.status = [unconfigured_status(name, values["port"], cause, failed, retry)]
        else:
            array.status = [
                link_status(name, link, driver.causes, values["reconnect_period_s"])
                for link in hw.links()
            ]
            array.status.append(
                pressures_status(
                    name, values["port"], hw, self._window.period, values["publish_rate_hz"]
                )
            )
        self._diag_pub.publish(array)

    def _warn_if_no_clock(self, now: float) -> None:
        """use_sim_time with no /clock yet: stamps are 0 (the hardware runs on regardless)."""
        driver, clock = self.driver, self.node.get_clock()
        if clock.ros_time_is_active and clock.now().nanoseconds == 0:
            text = "use_sim_time is true and no /clock has arrived: message stamps are 0"
            driver.log(driver.causes.report("clock", text, now, "warn"))
        else:
            driver.log(driver.causes.clear("clock", now, "/clock arrived"))
