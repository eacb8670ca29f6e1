"""driver_node's lifecycle by the book, driven as `ros2 lifecycle` and `ros2 param` drive it."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from driver_rig import DRIVER, Rig, driver_rig, values
from helpers import checkout_env, sim_runner, wait_until
from lifecycle_helpers import RosoutLog, change_state, get_state
from rclpy.node import Node
from ros_helpers import call, hardware_of, overrides, ros_context, sim_boards, spinning
from std_msgs.msg import Float64
from std_srvs.srv import SetBool
from test_driver_node import Probe

from octogripper_ros.nodes.driver_node import DriverNode

pytestmark = pytest.mark.ros


@pytest.fixture
def rig() -> Iterator[Rig]:
    with driver_rig() as made:
        yield made


def stamp_ns(msg: Any) -> int:
    stamp = msg.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def test_deactivate_then_activate_brings_every_stream_and_service_back(rig: Rig) -> None:
    wait_until(lambda: rig.counts()["arm_shape"] > 0, 3.0, "the first arm_shape")
    assert rig.transition("deactivate")
    assert get_state(rig.user, DRIVER) == "inactive"
    inactive_since = rig.driver.get_clock().now().nanoseconds
    time.sleep(1.0)  # asserting an absence: the window is the assertion
    # By stamp: a message stamped before the deactivate may still be on its way on a loaded
    # machine; none may be stamped after it (lifecycle publishers inactive).
    with rig.probe.lock:
        late = [m for m in rig.probe.inflation if stamp_ns(m) > inactive_since]
    assert late == [] and [m for m in rig.shapes if stamp_ns(m) > inactive_since] == []
    assert rig.transition("activate")
    # Every stream back: counts, not rates (a loaded machine slows them; bench/ has rates).
    before, wanted = rig.counts(), {"inflation": 50, "vacuum": 50, "arm_shape": 5, "diagnostics": 2}
    wait_until(
        lambda: all(rig.counts()[k] - before[k] >= n for k, n in wanted.items()),
        15.0,
        f"each stream back ({wanted} more messages)",
    )
    assert call(rig.user, SetBool, "set_vacuum", SetBool.Request(data=True)).success
    rig.probe.setpoint.publish(Float64(data=80_000.0))
    wait_until(lambda: rig.board.inflation_setpoint_kpa == pytest.approx(80.0), 3.0, "80 kPa")


def test_the_driver_knows_its_lifecycle_state_as_get_state_answers_it(rig: Rig) -> None:
    """The node's lifecycle_state is rclpy's own (no parallel flag to drift from it)."""
    assert get_state(rig.user, DRIVER) == rig.driver.lifecycle_state == "active"
    assert rig.driver.active
    steps = [("deactivate", "inactive"), ("cleanup", "unconfigured"), ("configure", "inactive")]
    for transition, state in [*steps, ("activate", "active")]:
        assert rig.transition(transition)
        assert get_state(rig.user, DRIVER) == rig.driver.lifecycle_state == state, transition
        assert rig.driver.active is (state == "active")
        assert rig.driver.reported_state == state
    rig.driver.close()  # the port closed outside the lifecycle (as end() closes it)
    assert rig.driver.lifecycle_state == "active" and not rig.driver.active
    answer = call(rig.user, SetBool, "set_vacuum", SetBool.Request(data=True))
    assert not answer.success
    assert answer.message == "driver is unconfigured: configure and activate it first"


def test_a_destroyed_driver_is_finalized_and_reading_that_is_safe() -> None:
    with ros_context() as context:
        driver = DriverNode(context=context, parameter_overrides=overrides(autostart=False))
        assert driver.lifecycle_state == "unconfigured" and not driver.active
        driver.destroy_node()  # frees rclpy's state machine: reading it now would crash
        assert driver.lifecycle_state == "finalized" and not driver.active


def test_services_say_the_state_while_inactive_and_vent_still_works(rig: Rig) -> None:
    rig.probe.setpoint.publish(Float64(data=60_000.0))
    wait_until(lambda: rig.board.inflation_setpoint_kpa == pytest.approx(60.0), 3.0, "60 kPa")
    assert rig.transition("deactivate")
    # deactivate vents: the VENT is on the wire before the transition answers, the board acts
    # on it as it arrives
    wait_until(lambda: rig.board.inflation_setpoint_kpa == 0.0, 1.0, "vented")
    answer = call(rig.user, SetBool, "set_vacuum", SetBool.Request(data=True))
    assert not answer.success and answer.message == "driver is inactive: activate it first"
    assert not rig.trigger("clear_faults").success
    assert rig.trigger("vent").success  # always safe: allowed while the port is open
    rig.probe.setpoint.publish(Float64(data=50_000.0))
    wait_until(lambda: rig.log.matching("ignored: the driver is inactive"), 3.0, "the refusal")
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert rig.transition("cleanup")
    answer = rig.trigger("vent")
    assert not answer.success and "unconfigured: configure and activate" in answer.message


def test_cleanup_set_configure_applies_the_new_value(rig: Rig) -> None:
    assert rig.board.publish_rate_hz == 100.0
    ok, why = rig.set("publish_rate_hz", 40.0)
    assert not ok and "read at configure" in why and "active" in why
    assert rig.transition("deactivate") and rig.transition("cleanup")
    assert rig.driver.hardware is None
    assert rig.set("publish_rate_hz", 40.0) == (True, "")
    assert rig.set("sim_gripper", "alpha_9") == (True, "")
    assert rig.transition("configure")
    assert hardware_of(rig.driver).wait_connected(5.0)
    assert rig.board.publish_rate_hz == 40.0
    assert rig.board.world.gripper.alpha_deg == 9.0
    assert rig.transition("activate")
    n = rig.counts()["inflation"]
    wait_until(lambda: rig.counts()["inflation"] > n + 20, 3.0, "publishing again")


def test_live_parameters_apply_at_once_and_unsafe_changes_are_refused(rig: Rig) -> None:
    ok, why = rig.set("max_inflation_kpa", 400.0)
    assert not ok and "out of range" in why
    ok, why = rig.set("control_rate_hz", "fast")
    assert not ok and "control_rate_hz" in why and "float" in why
    assert rig.set("control_rate_hz", 100.0) == (True, "")
    assert rig.set("frame_id", "left_hand") == (True, "")
    wait_until(
        lambda: rig.probe.vacuum and rig.probe.vacuum[-1].header.frame_id == "left_hand",
        3.0,
        "the new frame_id",
    )
    rig.probe.setpoint.publish(Float64(data=200_000.0))
    wait_until(lambda: rig.board.inflation_setpoint_kpa == pytest.approx(200.0), 3.0, "200 kPa")
    assert rig.set("max_inflation_kpa", 150.0) == (True, "")
    # Lowered at once: the target follows, and the board enforces the new limit itself.
    wait_until(lambda: rig.board.inflation_setpoint_kpa == pytest.approx(150.0), 3.0, "150 kPa")
    wait_until(lambda: rig.board.envelope.max_inflation_kpa == 150.0, 1.0, "the board's LIM")
    rig.probe.setpoint.publish(Float64(data=160_000.0))
    wait_until(lambda: hardware_of(rig.driver).refused_setpoints == 1, 3.0, "the refusal")
    assert "exceeds max_inflation 150.0" in hardware_of(rig.driver).last_refusal
    ok, why = rig.set("max_inflation_kpa", 250.0)
    assert not ok and "raising 'max_inflation_kpa' from 150.0 to 250.0" in why
    ok, why = rig.set("autostart", False)
    assert not ok


def test_a_failed_vent_on_deactivate_is_an_error_that_closes_the_port(rig: Rig) -> None:
    rig.probe.setpoint.publish(Float64(data=60_000.0))
    wait_until(lambda: rig.board.inflation_setpoint_kpa == pytest.approx(60.0), 3.0, "60 kPa")
    sim_boards(rig.driver)[0].cut_link()
    wait_until(lambda: not hardware_of(rig.driver).connected, 3.0, "the link lost")
    assert not rig.transition("deactivate")  # ERROR -> on_error -> unconfigured
    assert get_state(rig.user, DRIVER) == "unconfigured"
    assert rig.driver.hardware is None
    wait_until(
        lambda: rig.log.matching("deactivate could not vent", "error"), 3.0, "the error logged"
    )
    assert "configure to start again" in rig.log.matching("deactivate could not vent")[0]
    wait_until(
        lambda: (
            (s := rig.probe.latest_status("link")) is not None
            and s.level == DiagnosticStatus.ERROR
            and "could not vent" in s.message
        ),
        3.0,
        "the error on /diagnostics",
    )
    assert rig.transition("configure") and rig.transition("activate")  # and it recovers
    assert hardware_of(rig.driver).wait_connected(5.0)


def test_configure_fails_with_the_reason_when_the_port_cannot_be_opened(tmp_path: Path) -> None:
    link = tmp_path / "board"
    with ros_context() as context:
        driver = DriverNode(
            context=context, parameter_overrides=overrides(port=str(link), autostart=False)
        )
        user = Node("user", context=context)
        try:
            with spinning(context, driver, user):
                assert not change_state(user, DRIVER, "configure")
                assert get_state(user, DRIVER) == "unconfigured"
                runner = sim_runner(link_path=str(link)).start()
                try:
                    assert change_state(user, DRIVER, "configure")
                    assert hardware_of(driver).wait_connected(5.0)
                finally:
                    driver.close()
                    runner.stop()
        finally:
            driver.destroy_node()
            user.destroy_node()


def test_autostart_retries_configure_until_the_port_appears_logging_the_cause_once(
    tmp_path: Path,
) -> None:
    link = tmp_path / "board"
    runner = None
    with ros_context() as context:
        user = Node("user", context=context)
        log = RosoutLog(user, "octogripper_driver")
        probe = Probe(Node("probe", context=context))
        driver = DriverNode(
            context=context, parameter_overrides=overrides(port=str(link), reconnect_period_s=0.05)
        )
        try:
            with spinning(context, driver, user, probe.node):
                wait_until(
                    lambda: (
                        (s := probe.latest_status("link")) is not None
                        and "does not exist" in s.message
                        and "retrying configure every 0.05 s" in s.message
                    ),
                    3.0,
                    "the cause on /diagnostics",
                )
                wait_until(
                    lambda: int(values(probe.latest_status("link"))["failed_attempts"]) >= 15,
                    5.0,
                    "15 failed attempts (that the log must not repeat)",
                )
                runner = sim_runner(link_path=str(link)).start()
                wait_until(lambda: driver.lifecycle_state == "active", 5.0, "active by itself")
                wait_until(lambda: log.matching("connected to "), 5.0, "connected")
                assert log.matching("configure succeeded")
                assert len(log.matching("does not exist")) == 2  # the cause, then its clearing
                with log.lock:
                    texts = [m for _, m in log.lines]
                opening = [i for i, m in enumerate(texts) if m.startswith("opening ")]
                connected = [i for i, m in enumerate(texts) if m.startswith("connected to ")]
                assert opening[0] < connected[0]
        finally:
            driver.close()
            for node in (driver, user, probe.node):
                node.destroy_node()
            if runner is not None:
                runner.stop()


def test_bare_run_is_active_and_shutdown_ends_the_process(tmp_path: Path) -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "octogripper_ros.nodes.driver_node"],
        env=checkout_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        with ros_context() as context:
            user = Node("user", context=context)
            try:
                with spinning(context, user):
                    wait_until(
                        lambda: user.count_publishers(f"{DRIVER}/transition_event") > 0,
                        20.0,
                        "the driver process",
                    )
                    wait_until(lambda: get_state(user, DRIVER) == "active", 10.0, "active")
                    assert change_state(user, DRIVER, "shutdown")
                    assert process.wait(timeout=10.0) == 0
            finally:
                user.destroy_node()
    finally:
        if process.poll() is None:
            process.kill()
        _out, err = process.communicate(timeout=5)
    assert "Traceback" not in err
