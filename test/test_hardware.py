"""GripperHardware against boards that really trip: latched faults, two boards, the host's dwell.

Simulated time (sim_rig.py): the board's watchdog trips because the host really stalls, its
DWELL because the arm really stays inflated, and what reaches the board is read off the wire.
"""

from __future__ import annotations

import pytest
from sim_rig import Rig
from test_safety_property import user_setpoint

from octogripper_ros.hardware import GripperHardware
from octogripper_ros.hardware_types import FaultLatched, HardwareSettings, Line
from octogripper_ros.link import (
    LinkError,
    LinkLost,
    LinkSettings,
    LinkState,
    SerialPorts,
    Superseded,
)
from octogripper_ros.link import wire as p
from octogripper_ros.nodes.driver_diagnostics import link_values
from octogripper_ros.safety import EnvelopeError, SafetyEnvelope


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


def test_an_unanswered_setpoint_is_reported_once_the_lost_link_only_as_lost() -> None:
    rig = Rig()
    rig.board.faults_injected.frozen = True
    user_setpoint(rig, 50.0)
    rig.wait(1.0)
    warnings = [m for severity, m in rig.events if severity == "warn"]
    assert len(warnings) == 1 and "inflation setpoint not sent" in warnings[0]
    assert "no answer to INF" in warnings[0]
    assert ("error", "board on mem stopped answering") in rig.events  # once, as the link


def test_links_tell_each_link_apart() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0), split=True)
    trip_dwell(rig)
    rig.plugged = False
    rig.wait(0.1)
    rig.plugged = True
    rig.wait(1.0)
    links = {link.port: link for link in rig.hw.links()}
    assert links["inf"].lines == (Line.INFLATION,) and links["vac"].lines == (Line.VACUUM,)
    report = {port: link_values(link) for port, link in links.items()}
    inf, vac = report["inf"], report["vac"]
    assert (inf["lines"], vac["lines"]) == ("inflation", "vacuum")
    assert inf["state"] == "connected" and inf["message"].startswith("connected to octoboard")
    assert "DWELL" in inf["message"]  # latched when the link dropped: cleared by the handshake
    assert inf["reconnects"] == "1" and inf["board"] == "octoboard-sim"
    assert inf["faults"] == "none" and "inf does not exist" in inf["last_error"]
    client = rig.hw.clients[Line.INFLATION]
    stats, dec = client.stats, client.decoder_stats
    assert inf["frames_ok"] == str(dec.frames_ok) and int(inf["frames_ok"]) > 100
    assert inf["telemetry_frames"] == str(stats.telemetry_frames)
    assert inf["frames_rejected"] == inf["rejected_checksum"] == inf["rejected_malformed"] == "0"
    for key in ("stale_frames", "telemetry_dropped", "timeouts", "retries", "superseded"):
        assert inf[key] == str(getattr(stats, key)), key
    assert inf["board_restarts"] == "0"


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


def test_samples_are_handed_on_for_each_line_of_each_board() -> None:
    rig = Rig(split=True)
    rig.samples.clear()
    rig.wait(0.1)
    lines = {(s.line.value, s.faults) for s in rig.samples}
    assert lines == {("inflation", p.Fault(0)), ("vacuum", p.Fault(0))}
    last = rig.samples[-1]
    assert last.host_time == rig.clock.now or last.host_time > rig.clock.now - 0.02
    assert abs(last.board_time_ms / 1000 - rig.clock.now) < 0.02
    assert (s := rig.hw.last_sample(Line.VACUUM)) is not None and s.line is Line.VACUUM


def test_link_changes_go_to_on_link_when_given_else_to_on_event() -> None:
    for callback in (True, False):
        rig = Rig(link_callback=callback)
        rig.plugged = False
        rig.wait(0.05)
        assert all(rig.hw.last_sample(line) is None for line in Line)  # none survives a loss
        with pytest.raises(LinkError, match=r"^inflation line is not connected: disconnected: "):
            rig.hw.set_inflation_target(10.0)
        rig.plugged = True
        rig.wait(1.0)
        connected = "connected to octoboard-sim on mem"
        lost = "link to mem lost: [Errno 5] Input/output error (cable pulled)"
        if callback:
            assert ("mem", "disconnected", lost) in rig.links
            assert ("mem", "connected", connected) in rig.links
            assert not [e for e in rig.events if e[1] in (lost, connected)]
        else:
            assert ("error", lost) in rig.events and ("info", connected) in rig.events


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


def test_lowering_the_max_to_where_the_board_already_is_sends_no_setpoint() -> None:
    rig = Rig()
    user_setpoint(rig, 200.0)
    rig.wait(0.3)
    sent = len(rig.host_inf)
    rig.hw.lower_max_inflation(200.0)
    rig.wait(0.1)
    assert rig.host_inf[sent:] == [] and rig.board.envelope.max_inflation_kpa == 200.0


def test_before_the_link_is_up_nothing_is_latched_and_commands_fail_as_not_connected(
    tmp_path,
) -> None:
    hw = GripperHardware(HardwareSettings(port=str(tmp_path / "none")), SerialPorts(115200))
    assert hw.commanding is False  # not before start_commanding (a bool, as the property says)
    hw.start_commanding()
    assert hw.latched_faults == p.Fault(0)
    state = hw.state()
    assert (state.link, state.faults, state.refused_setpoints) == (
        LinkState.DISCONNECTED,
        p.Fault(0),
        0,
    )
    assert state.link_message == "not started" and not state.healthy
    [link] = hw.links()
    assert link.lines == (Line.INFLATION, Line.VACUUM) and link.identity is None
    report = link_values(link)
    assert report["lines"] == "inflation+vacuum" and report["board"] == ""
    assert report["callback_errors"] == "0" and report["last_callback_error"] == ""
    assert report["reconnects"] == "0" and report["faults"] == "none"
    with pytest.raises(LinkLost):
        hw.set_vacuum(True).result(0)


def test_the_state_users_act_on_names_the_worst_link_and_every_fault() -> None:
    rig = Rig(SafetyEnvelope(max_dwell_s=1.0), split=True)
    assert rig.hw.state().healthy and rig.hw.state().link is LinkState.CONNECTED
    trip_dwell(rig)
    state = rig.hw.state()
    assert state.faults == p.Fault.DWELL and not state.healthy
    user_setpoint(rig, 10.0)
    assert rig.hw.state().refused_setpoints == 1 and "DWELL" in rig.hw.state().last_refusal
    rig.plugged = False
    rig.wait(0.05)
    state = rig.hw.state()
    assert state.link is LinkState.DISCONNECTED and "inf" in state.link_message
    assert state.dwell_trips == rig.hw.dwell_trips


def test_a_first_ramp_step_of_exactly_the_resend_step_is_sent() -> None:
    rig = Rig(SafetyEnvelope(ramp_kpa_per_s=0.1), control=False)
    user_setpoint(rig, 50.0)
    rig.hw.control_step(2.0)
    rig.hw.control_step(3.0)  # 0.1 kPa/s for 1 s: exactly 0.1 kPa, the wire's resolution
    rig.wait(0.05)
    assert rig.host_inf == [0.1]


def test_stopping_vents_the_board_and_says_nothing_more() -> None:
    rig = Rig()
    user_setpoint(rig, 100.0)
    rig.wait(0.3)
    assert rig.hw.wait_connected(0.0)
    events = len(rig.events)
    assert rig.hw.stop() == "VENT sent, not yet confirmed by the board"  # none awaited
    assert rig.host_frames[-1].kind == "VENT"  # the last word on the wire
    rig.wait(0.05, check=False)
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert rig.events[events:] == [] and not rig.hw.connected
    assert not rig.hw.wait_connected(0.01)


def test_stopping_in_the_middle_of_a_reconnect_still_vents_and_says_so() -> None:
    rig = Rig()
    user_setpoint(rig, 100.0)
    rig.wait(0.3)
    rig.plugged = False  # the cable out and back: the board kept its 100 kPa
    rig.wait(0.05)
    rig.board.faults_injected.frozen = True  # and it does not answer the ID yet
    rig.plugged = True
    rig.wait(0.6)
    assert rig.hw.state().link is LinkState.CONNECTING and rig.host_frames[-1].kind == "ID"
    assert rig.hw.stop() == "VENT sent during the link's handshake, not confirmed"
    assert rig.host_frames[-1].kind == "VENT"


def test_stopping_with_the_link_down_says_it_could_not_vent() -> None:
    rig = Rig()
    rig.plugged = False
    rig.wait(0.05)
    sent = len(rig.host_frames)
    assert rig.hw.stop().startswith("not vented (the link is down)")
    assert rig.host_frames[sent:] == []


def test_stopping_two_boards_says_what_became_of_each_vent() -> None:
    rig = Rig(split=True)
    rig.plugged = False  # both links down: neither can be vented
    rig.wait(0.05)
    down = "not vented (the link is down): the board vents by its own watchdog"
    assert rig.hw.stop() == f"inf: {down}; vac: {down}"
