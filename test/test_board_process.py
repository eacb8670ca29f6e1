"""The driver against a simulated board in its own process: frozen, thawed, killed, restarted."""

from __future__ import annotations

import os
import signal
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from helpers import sim_runner, start_board_process, wait_until
from rclpy.node import Node
from ros_helpers import RIG_WATCHDOG_MS, hardware_of, overrides, ros_context, spinning
from std_msgs.msg import Float64
from test_driver_node import AMBIENT, Probe

from octogripper_ros.nodes.driver_node import DriverNode

pytestmark = pytest.mark.ros


@pytest.fixture
def setup(tmp_path: Path) -> Iterator[tuple[DriverNode, Probe, Path, list[subprocess.Popen]]]:
    link = tmp_path / "board"
    boards = [start_board_process(link, 30.0)]
    with ros_context() as context:
        driver = DriverNode(
            context=context,
            parameter_overrides=overrides(
                port=str(link),
                reconnect_period_s=0.1,
                ack_timeout_s=0.05,
                retries=1,
                watchdog_timeout_ms=RIG_WATCHDOG_MS,
            ),
        )
        probe = Probe(Node("probe", context=context))
        try:
            with spinning(context, driver, probe.node):
                assert hardware_of(driver).wait_connected(5.0)
                yield driver, probe, link, boards
        finally:
            driver.close()
            driver.destroy_node()
            probe.node.destroy_node()
            for board in boards:
                if board.poll() is None:
                    os.kill(board.pid, signal.SIGCONT)
                    board.terminate()
                    board.wait(timeout=10)


def link_level(probe: Probe) -> int | None:
    status = probe.latest_status("link")
    return None if status is None else status.level


def test_frozen_board_is_reported_then_recovered_without_replay(setup) -> None:
    driver, probe, _link, boards = setup
    hw = hardware_of(driver)

    def inflated() -> bool:
        if hw.inflation_target_kpa != 100.0:  # a drop of the link (a loaded machine) forgets it
            probe.setpoint.publish(Float64(data=100_000.0))
        return bool(probe.inflation) and probe.inflation[-1].fluid_pressure > AMBIENT + 80_000

    wait_until(inflated, 10.0, "inflated to 100 kPa")
    os.kill(boards[0].pid, signal.SIGSTOP)
    wait_until(lambda: link_level(probe) == DiagnosticStatus.ERROR, 5.0, "link error")
    assert "stopped answering" in hardware_of(driver).unique_clients[0].stats.last_error
    assert hardware_of(driver).inflation_target_kpa == 0.0  # forgotten, never to be replayed
    os.kill(boards[0].pid, signal.SIGCONT)
    wait_until(lambda: link_level(probe) == DiagnosticStatus.OK, 8.0, "link recovered")
    # Re-identified, vented: the inflation line falls to ambient and stays there.
    wait_until(lambda: abs(probe.inflation[-1].fluid_pressure - AMBIENT) < 3000, 3.0, "vented")


def test_killed_board_is_reported_and_a_restarted_one_is_picked_up(setup) -> None:
    driver, probe, link, boards = setup
    boards[0].kill()
    boards[0].wait(timeout=5)
    wait_until(lambda: link_level(probe) == DiagnosticStatus.ERROR, 5.0, "link error")
    message = probe.latest_status("link").message
    assert str(link) in message
    boards.append(start_board_process(link, 30.0))
    wait_until(lambda: link_level(probe) == DiagnosticStatus.OK, 8.0, "new board picked up")
    assert hardware_of(driver).unique_clients[0].stats.connects == 2


@pytest.mark.parametrize("case", ["missing", "wrong_device"])
def test_unusable_port_at_start_is_reported_on_diagnostics(tmp_path: Path, case: str) -> None:
    link = tmp_path / "board"
    runner = None
    if case == "wrong_device":
        runner = sim_runner(link_path=str(link)).start()
        runner.board.faults_injected.identity_model = "gps-receiver"
    expected = "does not exist" if case == "missing" else "gps-receiver"
    with ros_context() as context:
        driver = DriverNode(
            context=context, parameter_overrides=overrides(port=str(link), reconnect_period_s=0.1)
        )
        probe = Probe(Node("probe", context=context))
        try:
            with spinning(context, driver, probe.node):
                wait_until(
                    lambda: (
                        (s := probe.latest_status("link")) is not None
                        and s.level == DiagnosticStatus.ERROR
                        and expected in s.message
                    ),
                    5.0,
                    f"'{expected}' on /diagnostics",
                )
                status = probe.latest_status("link")
                assert status is not None and str(link) in status.message
        finally:
            driver.close()
            driver.destroy_node()
            probe.node.destroy_node()
            if runner is not None:
                runner.stop()
