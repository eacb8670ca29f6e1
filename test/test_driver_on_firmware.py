"""The driver, through its transport factory (port 'emulated'), on the reference firmware on an
emulated ATmega2560: it connects, commands, notices the MCU restart and replays nothing."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest
from helpers import wait_until

from octogripper_ros.driver_settings import driver_settings, transports_for
from octogripper_ros.emulated.factory import EmulatedBoards
from octogripper_ros.hardware import GripperHardware
from octogripper_ros.hardware_types import Line
from octogripper_ros.link import LinkState, PortRouter


@pytest.fixture
def driver() -> Iterator[tuple[GripperHardware, EmulatedBoards, list[str]]]:
    settings = driver_settings({"port": "emulated", "sim_scene": "empty", "sim_seed": 3})
    transports = transports_for(settings)
    assert isinstance(transports, PortRouter)
    boards = transports.factory_for("emulated")
    assert isinstance(boards, EmulatedBoards)
    events: list[str] = []
    hw = GripperHardware(settings.hardware, transports, on_event=lambda _s, m: events.append(m))
    hw.start_commanding()
    stop = threading.Event()

    def control() -> None:  # what driver_node's 50 Hz timer does
        while not stop.is_set():
            hw.control_step(time.monotonic())
            time.sleep(0.02)

    thread = threading.Thread(target=control, daemon=True)
    thread.start()
    hw.start()
    try:
        yield hw, boards, events
    finally:
        stop.set()
        thread.join(timeout=2.0)
        hw.stop()


def inflation(hw: GripperHardware) -> float:
    sample = hw.last_sample(Line.INFLATION)
    return float("nan") if sample is None else sample.kpa


def test_the_driver_notices_a_firmware_restart_and_replays_nothing(driver) -> None:
    hw, boards, events = driver
    assert hw.wait_connected(10.0)
    (link,) = hw.links()
    assert link.identity is not None and link.identity.model == "octoboard-mega2560"
    hw.set_inflation_target(150.0)
    wait_until(lambda: inflation(hw) > 140.0, 5.0, "inflated by the firmware")
    # The host calls it a restart when the board clock goes back by more than 1 s.
    wait_until(
        lambda: (s := hw.last_sample(Line.INFLATION)) is not None and s.board_time_ms > 1500,
        5.0,
        "1.5 s of board time",
    )
    boards.boards[0].reset()  # the MCU restarts: its clock goes back, its setpoints are gone
    wait_until(lambda: any("restarted" in m for m in events), 5.0, "the restart noticed")
    wait_until(lambda: hw.connected, 5.0, "connected again after the handshake")
    assert hw.inflation_target_kpa == 0.0  # forgotten, never replayed to the new boot
    wait_until(lambda: inflation(hw) < 3.0, 3.0, "vented and kept vented")
    time.sleep(0.3)
    assert inflation(hw) < 3.0
    (link,) = hw.links()
    assert link.stats.restarts == 1 and link.state is LinkState.CONNECTED
