"""driver_node with real rclpy on the simulated board over a pty."""

from __future__ import annotations

import itertools
import threading
from collections.abc import Iterator

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from helpers import wait_until
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from ros_helpers import RIG_LINK, call, hardware_of, overrides, ros_context, sim_boards, spinning
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import Marker

from octogripper_ros.link.wire import Fault
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.settings import SettingsError

AMBIENT = 101325.0
pytestmark = pytest.mark.ros


class Probe:
    """A user's node: subscribes to what the driver publishes, keeps the latest."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.lock = threading.Lock()
        self.inflation: list[FluidPressure] = []
        self.vacuum: list[FluidPressure] = []
        self.diagnostics: list[DiagnosticArray] = []
        node.create_subscription(
            FluidPressure,
            "inflation_pressure",
            lambda m: self._add(self.inflation, m),
            qos_profile_sensor_data,
        )
        node.create_subscription(
            FluidPressure,
            "vacuum_pressure",
            lambda m: self._add(self.vacuum, m),
            qos_profile_sensor_data,
        )
        node.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: self._add(self.diagnostics, m), 10
        )
        self.setpoint = node.create_publisher(Float64, "inflation_setpoint", 10)

    def _add(self, store: list, msg: object) -> None:
        with self.lock:
            store.append(msg)

    def latest_status(self, part: str) -> DiagnosticStatus | None:
        with self.lock:
            for array in reversed(self.diagnostics):
                for status in array.status:
                    if status.name.endswith(f": {part}"):
                        return status
        return None


@pytest.fixture
def driver_and_probe() -> Iterator[tuple[DriverNode, Probe]]:
    with ros_context() as context:
        driver = DriverNode(
            context=context,
            parameter_overrides=overrides(
                publish_rate_hz=200.0,
                sim_noise_kpa=0.3,
                reconnect_period_s=0.1,
                **RIG_LINK,
            ),
        )
        probe = Probe(Node("probe", context=context))
        try:
            with spinning(context, driver, probe.node):
                assert hardware_of(driver).wait_connected(5.0)
                yield driver, probe
        finally:
            driver.close()  # stop the I/O threads before their publishers go away
            driver.destroy_node()
            probe.node.destroy_node()


def test_pressures_arrive_at_the_configured_rate_in_pascals(driver_and_probe) -> None:
    driver, probe = driver_and_probe
    client = hardware_of(driver).unique_clients[0]
    # The board streams at the configured rate; every frame it sends reaches the topics.
    assert sim_boards(driver)[0].board.publish_rate_hz == 200.0
    wait_until(lambda: len(probe.vacuum) > 20, 5.0, "first pressures")
    frames_before, received_before = client.stats.telemetry_frames, len(probe.vacuum)
    wait_until(lambda: client.stats.telemetry_frames - frames_before >= 200, 10.0, "200 frames")
    frames = client.stats.telemetry_frames - frames_before
    wait_until(
        lambda: len(probe.vacuum) - received_before >= 0.95 * frames,
        10.0,
        "the topics to carry the frames",
    )
    assert client.stats.telemetry_dropped == 0
    with probe.lock:
        msgs = probe.vacuum[-50:]
    assert all(abs(m.fluid_pressure - AMBIENT) < 3000 for m in msgs)  # absolute Pa, vented
    assert msgs[-1].variance > 0 and msgs[-1].header.frame_id == "octogripper"
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in msgs]
    assert all(b >= a for a, b in itertools.pairwise(stamps))


def test_set_vacuum_true_pulls_the_reading_below_ambient(driver_and_probe) -> None:
    _driver, probe = driver_and_probe
    response = call(probe.node, SetBool, "set_vacuum", SetBool.Request(data=True))
    assert response.success, response.message
    wait_until(
        lambda: probe.vacuum and probe.vacuum[-1].fluid_pressure < AMBIENT - 40000,
        3.0,
        "vacuum below ambient",
    )


def test_out_of_envelope_setpoint_is_refused_and_never_reaches_the_board(driver_and_probe) -> None:
    driver, probe = driver_and_probe
    board = sim_boards(driver)[0].board
    seen = len(probe.diagnostics)
    probe.setpoint.publish(Float64(data=270_000.0))  # 270 kPa > max_inflation 250 kPa
    wait_until(lambda: hardware_of(driver).refused_setpoints == 1, 3.0, "refusal")
    assert "max_inflation" in hardware_of(driver).last_refusal
    probe.setpoint.publish(Float64(data=100_000.0))
    wait_until(lambda: board.inflation_setpoint_kpa == pytest.approx(100.0), 3.0, "100 kPa")
    assert board.max_inflation_seen_kpa < 110.0
    # WARN lasts the one period the refusal fell in: look at every report since, not the last.
    wait_until(
        lambda: any(
            s.name.endswith(": pressures") and s.level == DiagnosticStatus.WARN
            for array in list(probe.diagnostics)[seen:]
            for s in array.status
        ),
        3.0,
        "refusal on /diagnostics",
    )


def test_ramp_limits_the_setpoint_the_board_receives(driver_and_probe) -> None:
    driver, probe = driver_and_probe
    board = sim_boards(driver)[0].board
    probe.setpoint.publish(Float64(data=250_000.0))
    wait_until(lambda: board.inflation_setpoint_kpa > 0.0, 3.0, "first ramp step")
    assert board.inflation_setpoint_kpa < 200.0  # 2000 kPa/s at 50 Hz: steps, not a jump
    wait_until(lambda: board.inflation_setpoint_kpa == pytest.approx(250.0), 3.0, "ramp top")


def test_vent_brings_both_lines_to_ambient(driver_and_probe) -> None:
    _driver, probe = driver_and_probe
    assert call(probe.node, SetBool, "set_vacuum", SetBool.Request(data=True)).success
    probe.setpoint.publish(Float64(data=150_000.0))
    wait_until(
        lambda: probe.inflation and probe.inflation[-1].fluid_pressure > AMBIENT + 100_000,
        3.0,
        "inflated",
    )
    assert call(probe.node, Trigger, "vent", Trigger.Request()).success
    wait_until(
        lambda: (
            abs(probe.inflation[-1].fluid_pressure - AMBIENT) < 2000
            and abs(probe.vacuum[-1].fluid_pressure - AMBIENT) < 2000
        ),
        3.0,
        "ambient",
    )


def test_cut_link_shows_on_diagnostics_and_recovers(driver_and_probe) -> None:
    driver, probe = driver_and_probe
    runner = sim_boards(driver)[0]
    probe.setpoint.publish(Float64(data=80_000.0))
    wait_until(lambda: runner.board.inflation_setpoint_kpa > 70.0, 3.0, "setpoint applied")
    runner.cut_link()
    wait_until(
        lambda: (
            (s := probe.latest_status("link")) is not None and s.level == DiagnosticStatus.ERROR
        ),
        4.0,
        "link error on /diagnostics",
    )
    assert "does not exist" in probe.latest_status("link").message or "lost" in (
        probe.latest_status("link").message
    )
    runner.restore_link()
    wait_until(lambda: probe.latest_status("link").level == DiagnosticStatus.OK, 5.0, "recovery")
    values = {kv.key: kv.value for kv in probe.latest_status("link").values}
    assert int(values["reconnects"]) >= 1
    assert runner.board.inflation_setpoint_kpa == 0.0  # the old setpoint was not replayed


@pytest.mark.parametrize(
    "bad, name",
    [
        ({"max_inflation_kpa": 400.0}, "max_inflation_kpa"),
        ({"publish_rate_hz": "fast"}, "publish_rate_hz"),
        ({"sim_scene": "no_such_scene"}, "sim_scene"),
        ({"sim_gripper": "alpha_42"}, "sim_gripper"),
        ({"heartbeat_period_s": 0.5}, "heartbeat"),
    ],
)
def test_bad_parameter_stops_the_node_naming_it(bad: dict, name: str) -> None:
    with ros_context() as context, pytest.raises(SettingsError, match=name):
        DriverNode(context=context, parameter_overrides=overrides(**bad))


def test_regulator_and_vacuum_generator_on_separate_ports() -> None:
    with ros_context() as context:
        driver = DriverNode(context=context, parameter_overrides=overrides(vacuum_port="sim"))
        probe = Probe(Node("probe", context=context))
        try:
            with spinning(context, driver, probe.node):
                hw = hardware_of(driver)
                assert hw.wait_connected(5.0)
                assert len(hw.unique_clients) == 2 and len(sim_boards(driver)) == 2
                inf_board, vac_board = (r.board for r in sim_boards(driver))
                assert inf_board.config.lines == {"INF"} and vac_board.config.lines == {"VAC"}
                assert call(probe.node, SetBool, "set_vacuum", SetBool.Request(data=True)).success
                assert vac_board.vacuum_setpoint_kpa == -80.0
                assert "VAC" not in inf_board.request_log
                wait_until(
                    lambda: probe.vacuum and probe.vacuum[-1].fluid_pressure < AMBIENT - 40000,
                    3.0,
                    "vacuum from its own board",
                )
                wait_until(lambda: len(probe.inflation) > 10, 3.0, "inflation from the other")
        finally:
            driver.close()
            driver.destroy_node()
            probe.node.destroy_node()


def test_two_namespaced_grippers_do_not_see_each_other() -> None:
    with ros_context() as context:
        left = DriverNode(context=context, namespace="left")
        right = DriverNode(context=context, namespace="right")
        user = Node("user", context=context)
        left_probe = Probe(Node("probe", namespace="left", context=context))
        try:
            with spinning(context, left, right, user, left_probe.node):
                assert hardware_of(left).wait_connected(5.0) and hardware_of(right).wait_connected(
                    5.0
                )
                ok = call(user, SetBool, "/left/set_vacuum", SetBool.Request(data=True))
                assert ok.success
                wait_until(
                    lambda: (
                        left_probe.vacuum and left_probe.vacuum[-1].fluid_pressure < AMBIENT - 40000
                    ),
                    3.0,
                    "left vacuum",
                )
                assert left_probe.vacuum[-1].header.frame_id == "left/octogripper"  # its own
                assert sim_boards(right)[0].board.vacuum_setpoint_kpa == 0.0
                sim_boards(right)[0].cut_link()
                wait_until(
                    lambda: left_probe.latest_status("link") is not None,
                    3.0,
                    "left diagnostics",
                )
                wait_until(
                    lambda: any(
                        s.name.startswith("/right/") and s.level == DiagnosticStatus.ERROR
                        for a in left_probe.diagnostics
                        for s in a.status
                    ),
                    4.0,
                    "right's link error",
                )
                # The fault on the right gripper leaves the left one connected and publishing.
                assert hardware_of(left).connected
                n = len(left_probe.vacuum)
                wait_until(lambda: len(left_probe.vacuum) > n + 20, 3.0, "left still streams")
        finally:
            for node in (left, right):
                node.close()
                node.destroy_node()
            user.destroy_node()
            left_probe.node.destroy_node()


def test_an_integer_is_accepted_where_a_float_is_declared() -> None:
    with ros_context() as context:
        node = DriverNode(
            context=context, parameter_overrides=overrides(publish_rate_hz=200, autostart=False)
        )
        try:
            assert node.values["publish_rate_hz"] == 200.0
            assert isinstance(node.values["publish_rate_hz"], float)
        finally:
            node.destroy_node()


def test_arm_shape_marker_bends_as_the_arm_is_inflated(driver_and_probe) -> None:
    _driver, probe = driver_and_probe
    shapes: list[Marker] = []
    probe.node.create_subscription(Marker, "arm_shape", shapes.append, 10)
    wait_until(lambda: len(shapes) > 0, 3.0, "a straight arm")
    straight = shapes[-1]
    probe.setpoint.publish(Float64(data=200_000.0))
    wait_until(
        lambda: probe.inflation and probe.inflation[-1].fluid_pressure > AMBIENT + 190_000,
        3.0,
        "inflated",
    )
    n = len(shapes)
    wait_until(lambda: len(shapes) > n + 1, 3.0, "a bent arm")
    bent = shapes[-1]
    assert bent.type == Marker.LINE_STRIP and len(bent.points) > 10

    def chord(m: Marker) -> float:
        a, b = m.points[0], m.points[-1]
        return ((a.x - b.x) ** 2 + (a.y - b.y) ** 2) ** 0.5

    assert chord(straight) == pytest.approx(0.2, rel=0.05)  # 200 mm arm, straight
    assert chord(bent) < 0.8 * chord(straight)  # curled: base and tip come closer


def test_clear_faults_says_what_the_board_had_latched(driver_and_probe) -> None:
    driver, probe = driver_and_probe
    board = sim_boards(driver)[0].board
    board.faults |= Fault.DWELL
    wait_until(
        lambda: (
            (s := probe.latest_status("pressures")) is not None
            and s.level == DiagnosticStatus.ERROR
            and "DWELL" in s.message
        ),
        3.0,
        "the latched fault on /diagnostics",
    )
    response = call(probe.node, Trigger, "clear_faults", Trigger.Request())
    assert response.success and "DWELL" in response.message
    assert board.faults == Fault(0)


def test_a_watchdog_trip_on_the_board_voids_the_hosts_setpoints(driver_and_probe) -> None:
    driver, probe = driver_and_probe
    board = sim_boards(driver)[0].board
    probe.setpoint.publish(Float64(data=120_000.0))
    wait_until(lambda: board.inflation_setpoint_kpa == pytest.approx(120.0), 3.0, "120 kPa")
    # As if the host had gone quiet past the watchdog: the board vents and latches WATCHDOG.
    board.inflation_setpoint_kpa = 0.0
    board.faults |= Fault.WATCHDOG
    wait_until(lambda: hardware_of(driver).inflation_target_kpa == 0.0, 3.0, "setpoint forgotten")
    assert call(probe.node, Trigger, "clear_faults", Trigger.Request()).success
    wait_until(lambda: probe.inflation[-1].fluid_pressure < AMBIENT + 5000, 3.0, "stays vented")
    assert board.inflation_setpoint_kpa == 0.0  # nothing stale was sent after the clear
