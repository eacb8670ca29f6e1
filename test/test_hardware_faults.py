"""GripperHardware against boards that really trip: latched faults, two boards, the host's dwell.

Simulated time (sim_rig.py): the board's watchdog trips because the host really stalls, its
DWELL because the arm really stays inflated, and what reaches the board is read off the wire.
"""

from __future__ import annotations

import pytest
from sim_rig import Rig
from test_safety_property import user_setpoint

from octogripper_ros.hardware_types import FaultLatched
from octogripper_ros.link import (
    LinkSettings,
)
from octogripper_ros.link import wire as p
from octogripper_ros.safety import SafetyEnvelope


def trip_watchdog(rig: Rig) -> None:
    user_setpoint(rig, 100.0)
    rig.wait(0.5)
    assert rig.board.inflation_setpoint_kpa == 100.0
    rig.wait(1.0, host_alive=False)  # the driver freezes for 1 s: the board vents by itself
    rig.wait(0.1)
    assert p.Fault.WATCHDOG in rig.board.faults


def trip_dwell(rig: Rig) -> None:
    user_setpoint(rig, 200.0)
    rig.wait(1.3)  # max_dwell_s 1.0: the board's own DWELL trips
    assert p.Fault.DWELL in rig.board.faults


@pytest.mark.parametrize("trip", [trip_watchdog, trip_dwell], ids=["watchdog", "dwell"])
def test_setpoint_while_a_fault_is_latched_is_refused_and_never_applied_later(trip) -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0))
    trip(rig)
    hw = rig.hw
    assert hw.inflation_target_kpa == 0.0  # the board vented itself: the host forgot it too
    refused = hw.refused_setpoints
    with pytest.raises(FaultLatched, match="clear_faults"):
        hw.set_inflation_target(100.0)
    user_setpoint(rig, 100.0)  # as driver_node does it: refused with the reason, and counted
    assert hw.refused_setpoints == refused + 1 and "latched" in hw.last_refusal
    assert hw.inflation_target_kpa == 0.0
    with pytest.raises(FaultLatched):
        hw.set_vacuum(True).result(0)
    rig.wait(0.2)
    assert not [m for severity, m in rig.events if severity == "warn" and "not sent" in m]
    sent = len(rig.host_inf)
    answer = hw.clear_faults()
    rig.wait(1.0)  # no fresh command after the clear: both lines stay at zero
    assert answer.result(0) in ("WATCHDOG", "DWELL")
    assert rig.board.faults == p.Fault(0)
    assert rig.board.inflation_setpoint_kpa == 0.0 and rig.board.vacuum_setpoint_kpa == 0.0
    assert rig.board.world.inflation.pressure_kpa < 1.0
    assert all(value == 0.0 for value in rig.host_inf[sent:]), rig.host_inf[sent:]
    user_setpoint(rig, 80.0)  # a fresh command after the clear is carried out
    rig.wait(0.5)
    assert rig.board.inflation_setpoint_kpa == 80.0
    rig.check()


def test_a_fault_on_one_board_is_news_once_not_at_every_frame_of_the_other() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0), split=True)
    vacuum_board = rig.boards["vac"]
    trip_dwell(rig)  # only the regulator's board latches DWELL
    rig.wait(0.5)  # 50 frames from each board meanwhile
    vented = [m for severity, m in rig.events if "vented on its own" in m]
    assert len(vented) == 1, vented
    assert rig.hw.board_faults() == {"inf": p.Fault.DWELL, "vac": p.Fault(0)}
    # The vacuum board has nothing latched: it still takes commands.
    answer = rig.hw.set_vacuum(True)
    rig.wait(0.1)
    assert answer.result(0).startswith("vacuum on")
    assert vacuum_board.vacuum_setpoint_kpa == -80.0
    with pytest.raises(FaultLatched, match="board on inf"):
        rig.hw.set_inflation_target(50.0)


def test_the_hosts_own_dwell_check_vents_when_the_board_does_not() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0))
    rig.board.faults_injected.no_dwell_limit = True  # a firmware that never trips DWELL
    user_setpoint(rig, 200.0)
    rig.wait(0.9)
    assert rig.board.world.inflation.pressure_kpa > 190.0
    rig.wait(0.4)
    assert rig.hw.dwell_trips == 1 and not rig.board.faults
    assert rig.board.inflation_setpoint_kpa == 0.0  # the host told the board itself
    assert rig.board.world.inflation.pressure_kpa < 20.0


def test_with_a_fault_latched_zero_is_still_accepted_and_anything_above_refused() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0))
    trip_watchdog(rig)
    rig.hw.set_inflation_target(0.0)  # the safe direction is always allowed
    with pytest.raises(FaultLatched, match=r"inflation setpoint 0\.5 kPa refused.*WATCHDOG"):
        rig.hw.set_inflation_target(0.5)
    with pytest.raises(FaultLatched, match="vacuum on refused: the board on mem has WATCHDOG"):
        rig.hw.set_vacuum(True).result(0)
    assert rig.hw.set_vacuum(False)  # off is always allowed
    rig.hw.refuse("one")
    rig.hw.refuse("two")
    assert (rig.hw.refused_setpoints, rig.hw.last_refusal) == (2, "two")


def test_after_clear_faults_a_fresh_command_needs_no_wait_for_telemetry() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0), link=LinkSettings(publish_rate_hz=1.0))
    trip_watchdog(rig)
    answer = rig.hw.clear_faults()
    while not answer.done():
        rig.wait(0.005)
    assert answer.result(0) == "WATCHDOG"
    assert rig.hw.latched_faults == p.Fault(0)  # the board said so: no frame needed
    rig.hw.set_inflation_target(80.0)  # at 1 Hz no telemetry has come since the clear


def test_clear_faults_answers_for_each_board() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0), split=True)
    trip_dwell(rig)
    answer = rig.hw.clear_faults()
    rig.wait(0.1)
    assert answer.result(0) == "DWELL, none"


def test_a_fault_latched_when_the_link_dropped_is_forgotten_once_it_is_back() -> None:
    # At 1 Hz the first frame after the reconnect comes late: the handshake's CLR is what says
    # the board has nothing latched any more.
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0), link=LinkSettings(publish_rate_hz=1.0))
    trip_watchdog(rig)
    rig.plugged = False
    rig.wait(0.05)
    rig.plugged = True
    while not rig.hw.connected:
        rig.wait(0.005)
    rig.hw.set_inflation_target(50.0)


def test_the_messages_a_user_sees_about_faults_and_dwell() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0))
    rig.board.faults_injected.no_dwell_limit = True
    for trip in (1, 2):
        user_setpoint(rig, 200.0)
        rig.wait(1.1)
        assert rig.hw.dwell_trips == trip
    assert rig.events.count(("error", "inflation held over 1 s: vented")) == 2
    rig.board.faults |= p.Fault.OVERPRESSURE  # as its telemetry reports it
    rig.wait(0.05)
    message = (
        "board on mem vented on its own: OVERPRESSURE latched; call clear_faults to command "
        "it again"
    )
    assert ("error", message) in rig.events
    with pytest.raises(FaultLatched) as info:
        rig.hw.set_inflation_target(10.0)
    assert str(info.value) == (
        "inflation setpoint 10.0 kPa refused: the board on mem has OVERPRESSURE latched (it "
        "vented by itself); call clear_faults, then command again"
    )
