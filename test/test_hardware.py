"""GripperHardware's setpoints against a simulated board: vent overtaking, lost links, lowering the
maximum, one rise at a time, the ramp's last step.

Simulated time (sim_rig.py): what reaches the board is read off the wire.
Faults are test_hardware_faults.py's; links, their views and stopping test_hardware_links.py's.
"""

from __future__ import annotations

import pytest
from sim_rig import Rig
from test_safety_property import user_setpoint

from octogripper_ros.hardware_types import Line
from octogripper_ros.link import (
    Superseded,
)
from octogripper_ros.safety import EnvelopeError, SafetyEnvelope


def test_vent_overtakes_a_setpoint_on_a_slow_board_and_nothing_lands_after_it() -> None:
    rig = Rig()
    rig.board.faults_injected.response_delay_s = 0.15  # every answer 150 ms late
    user_setpoint(rig, 150.0)
    rig.wait(0.05)  # the first ramp step is on the wire, unanswered
    assert rig.host_inf and rig.board.inflation_setpoint_kpa > 0.0
    answer = rig.hw.vent()
    rig.wait(0.5)
    assert answer.result(0) == "both lines vented"
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert rig.host_inf[-1] == 0.0  # after the vent only 0 ever went out
    assert rig.hw.unique_clients[0].stats.superseded >= 1 or len(rig.host_inf) == 1
    rig.wait(1.0)
    assert rig.board.world.inflation.pressure_kpa < 1.0


def test_a_setpoint_overtaken_by_vent_fails_as_superseded() -> None:
    rig = Rig()
    rig.board.faults_injected.frozen = True  # nothing is ever answered
    client = rig.hw.clients[Line.INFLATION]
    setpoint = client.set_inflation(100.0)
    rig.wait(0.01)
    vent = client.vent()
    rig.wait(0.01)
    with pytest.raises(Superseded):
        setpoint.result(0)
    assert not vent.done()  # on the wire, waiting for its answer
    assert rig.host_inf == [100.0]  # never resent after the vent


def test_a_lost_link_voids_the_setpoint_and_nothing_is_replayed_after_the_reconnect() -> None:
    rig = Rig()
    user_setpoint(rig, 120.0)
    rig.wait(0.3)
    assert rig.board.inflation_setpoint_kpa == 120.0
    rig.plugged = False  # the cable is pulled
    rig.wait(0.1)
    assert rig.hw.inflation_target_kpa == 0.0 and not rig.hw.connected
    assert rig.hw.last_refusal == "" and rig.hw.refused_setpoints == 0
    sent = len(rig.host_inf)
    rig.plugged = True
    rig.wait(1.0)  # re-opened, re-identified, vented by the handshake
    assert rig.hw.connected and rig.hw.unique_clients[0].stats.connects == 2
    rig.wait(1.0)
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert rig.host_inf[sent:] == []  # not a single INF from before the loss
    assert rig.board.world.inflation.pressure_kpa < 1.0


def test_lowering_max_inflation_lowers_the_board_first_then_its_own_limit() -> None:
    rig = Rig()
    user_setpoint(rig, 200.0)
    rig.wait(0.3)
    assert rig.board.inflation_setpoint_kpa == 200.0
    answer = rig.hw.lower_max_inflation(100.04)
    rig.wait(0.2)
    assert answer.result(0) == "max inflation 100.04 kPa"
    assert rig.board.inflation_setpoint_kpa == 100.0  # on the wire grid, below the new max
    assert rig.board.envelope.max_inflation_kpa == pytest.approx(100.04)
    assert rig.hw.inflation_target_kpa == 100.04
    with pytest.raises(EnvelopeError, match="max_inflation"):
        rig.hw.set_inflation_target(150.0)
    with pytest.raises(EnvelopeError, match="only be lowered"):
        rig.hw.lower_max_inflation(120.0)
    sent = len(rig.host_frames)
    rig.plugged = False
    rig.wait(0.1)
    rig.plugged = True
    rig.wait(1.0)  # a reconnect's handshake asks the board for the lowered limit again
    [lim] = [f for f in rig.host_frames[sent:] if f.kind == "LIM"]
    assert lim.fields[0] == "100.04"
    rig.check()


def test_vacuum_on_and_off_reach_the_board_and_the_state_follows_its_telemetry() -> None:
    rig = Rig()
    on = rig.hw.set_vacuum(True)
    rig.wait(0.1)
    assert on.result(0) == "vacuum on (-80.0 kPa)" and rig.board.vacuum_setpoint_kpa == -80.0
    assert rig.hw.vacuum_on
    off = rig.hw.set_vacuum(False)
    rig.wait(0.1)
    assert off.result(0) == "vacuum off (0.0 kPa)" and rig.board.vacuum_setpoint_kpa == 0.0
    assert not rig.hw.vacuum_on


def test_a_slow_board_gets_one_rise_at_a_time() -> None:
    rig = Rig(SafetyEnvelope(ramp_kpa_per_s=500.0))
    rig.board.faults_injected.response_delay_s = 0.15
    user_setpoint(rig, 200.0)
    rig.wait(0.5)  # 25 control steps, 0.4 s of ramp
    assert 2 <= len(rig.host_inf) <= 4, rig.host_inf  # one per answer, not one per step
    rig.wait(1.0)
    assert rig.board.inflation_setpoint_kpa == 200.0
    assert len(rig.host_inf) <= 5 and rig.host_inf.count(200.0) == 1, rig.host_inf


def test_lowering_to_the_same_max_or_off_the_wire_grid() -> None:
    rig = Rig()
    user_setpoint(rig, 200.0)
    rig.wait(0.3)
    assert rig.hw.lower_max_inflation(250.0)  # the same max: allowed, changes nothing
    rig.wait(0.1)
    assert rig.board.inflation_setpoint_kpa == 200.0
    rig.hw.lower_max_inflation(100.1)
    rig.wait(0.2)
    assert rig.board.inflation_setpoint_kpa == pytest.approx(100.1)  # a 32-bit board's float


def test_the_ramps_last_step_goes_out_though_smaller_than_the_resend_step() -> None:
    rig = Rig(SafetyEnvelope(ramp_kpa_per_s=2000.0), control=False)
    hw, t0 = rig.hw, rig.clock.now
    user_setpoint(rig, 200.0)
    hw.control_step(t0)  # the ramp starts here
    rig.wait(0.09997)
    hw.control_step(t0 + 0.09997)  # 199.94 kPa: on the wire as 199.9
    rig.wait(0.01)  # answered
    hw.control_step(t0 + 0.09999)  # 199.98: 0.08 more, not the end: not worth a frame
    rig.wait(0.05)
    assert rig.host_inf == [199.9] and rig.board.inflation_setpoint_kpa == pytest.approx(199.9)
    hw.control_step(rig.clock.now)  # 200.0: only 0.06 more, but the ramp's end
    rig.wait(0.05)
    assert rig.host_inf == [199.9, 200.0] and rig.board.inflation_setpoint_kpa == 200.0
    hw.control_step(rig.clock.now)
    rig.wait(0.05)
    assert rig.host_inf == [199.9, 200.0]  # there: nothing more


def test_a_lower_setpoint_overtakes_a_rise_to_a_slow_board_once() -> None:
    rig = Rig(SafetyEnvelope(ramp_kpa_per_s=5000.0))
    rig.board.faults_injected.response_delay_s = 0.15
    user_setpoint(rig, 50.0)  # one step of the ramp at 50 Hz
    rig.wait(0.05)
    assert rig.host_inf == [50.0]  # outstanding
    user_setpoint(rig, 0.0)  # queued behind it at once: a fall does not wait for the answer
    rig.wait(0.6)
    assert rig.host_inf == [50.0, 0.0]  # and goes out once
    assert rig.board.inflation_setpoint_kpa == 0.0


def test_lowering_the_max_to_where_the_board_already_is_sends_no_setpoint() -> None:
    rig = Rig()
    user_setpoint(rig, 200.0)
    rig.wait(0.3)
    sent = len(rig.host_inf)
    rig.hw.lower_max_inflation(200.0)
    rig.wait(0.1)
    assert rig.host_inf[sent:] == [] and rig.board.envelope.max_inflation_kpa == 200.0


def test_a_first_ramp_step_of_exactly_the_resend_step_is_sent() -> None:
    rig = Rig(SafetyEnvelope(ramp_kpa_per_s=0.1), control=False)
    user_setpoint(rig, 50.0)
    rig.hw.control_step(2.0)
    rig.hw.control_step(3.0)  # 0.1 kPa/s for 1 s: exactly 0.1 kPa, the wire's resolution
    rig.wait(0.05)
    assert rig.host_inf == [0.1]
