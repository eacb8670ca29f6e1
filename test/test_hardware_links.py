"""GripperHardware's links: one or two boards, what each link is seen as, samples and link
changes handed on, and stopping (every stop vents and says what became of each vent).

Simulated time (sim_rig.py); what reaches the board is read off the wire.
"""

from __future__ import annotations

import pytest
from sim_rig import Rig
from test_hardware_faults import trip_dwell
from test_safety_property import user_setpoint

from octogripper_ros.hardware import GripperHardware
from octogripper_ros.hardware_types import HardwareSettings, Line
from octogripper_ros.link import (
    LinkDown,
    LinkError,
    LinkState,
    SerialPorts,
)
from octogripper_ros.link import wire as p
from octogripper_ros.nodes.driver_diagnostics import link_values
from octogripper_ros.safety import SafetyEnvelope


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
    with pytest.raises(LinkDown):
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
