"""The ramp's last step reaches the board even when it is smaller than the resend threshold."""

from __future__ import annotations

import pytest
from helpers import wait_until

from octogripper_ros.hardware import GripperHardware
from octogripper_ros.hardware_types import HardwareSettings
from octogripper_ros.safety import SafetyEnvelope
from octogripper_ros.sim.factory import SimBoards, SimSettings


def test_a_ramp_ending_a_hair_short_still_sends_the_exact_target() -> None:
    settings = HardwareSettings(envelope=SafetyEnvelope(ramp_kpa_per_s=2000.0))
    boards = SimBoards(SimSettings(scene="empty"), baud=115200)
    hw = GripperHardware(settings, boards)
    hw.start_commanding()
    hw.start()
    try:
        assert hw.wait_connected(5.0)
        board = boards.runners[0].board
        hw.set_inflation_target(200.0)
        hw.control_step(0.0)  # the ramp starts here
        hw.control_step(0.09997)  # 199.94 kPa: on the wire as 199.9
        wait_until(lambda: board.inflation_setpoint_kpa == pytest.approx(199.9), 3.0, "199.9")

        # 200.0: only 0.06 kPa more, but the ramp's end (sent once 199.9 is answered: one rise
        # at a time, so the step is tried until then)
        def stepped_to_200() -> bool:
            hw.control_step(0.2)
            return bool(board.inflation_setpoint_kpa == pytest.approx(200.0))

        wait_until(stepped_to_200, 3.0, "200")
    finally:
        hw.stop()
