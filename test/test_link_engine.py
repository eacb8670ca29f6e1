"""The LinkEngine's connection rules (handshake, loss, reopen, reboot), through its public API
and an injected clock."""

from __future__ import annotations

from dataclasses import replace

import pytest
from link_wire import BOTH, LIMITS, SETTINGS, Wire, tel

from octogripper_ros.link import (
    Close,
    LinkDown,
    LinkEngine,
    LinkState,
    Open,
    Request,
    StateChanged,
    TelemetryReceived,
)
from octogripper_ros.link import wire as p


def test_handshake_identifies_vents_sets_limits_clears_and_sets_the_rate_in_that_order() -> None:
    wire = Wire()
    wire.connect()
    assert [(f.kind, f.fields) for f in wire.sent] == [
        ("ID", ()),
        ("VENT", ()),  # the safe state before anything else
        ("LIM", ("200", "900", "30", "400")),
        ("CLR", ()),
        ("RATE", ("50",)),
    ]
    states = [e.state for e in wire.events if isinstance(e, StateChanged)]
    assert states == [LinkState.CONNECTING, LinkState.CONNECTED]


def test_no_telemetry_is_handed_on_before_the_handshake_is_done() -> None:
    wire = Wire()
    wire.poll()
    [identify] = wire.run(wire.engine.opened(0.0))
    assert not [e for e in wire.engine.feed(tel(1, 10), 0.0) if isinstance(e, TelemetryReceived)]
    frames = wire.answer(identify)
    while frames:
        frames = wire.answer(frames[0])
    assert [e for e in wire.engine.feed(tel(2, 20), 0.0) if isinstance(e, TelemetryReceived)]


@pytest.mark.parametrize("outstanding", ["ID", "VENT", "LIM", "CLR", "RATE"])
def test_limits_changed_during_the_handshake_reach_the_board_before_it_is_connected(
    outstanding: str,
) -> None:
    # A maximum lowered while the link handshakes: set_limits is refused (not connected), so
    # the handshake itself must carry the new limits, whichever step it had come to.
    wire = Wire()
    wire.poll()
    frames = wire.run(wire.engine.opened(0.0))
    while frames[0].kind != outstanding:
        frames = wire.answer(frames[0])
    lowered = replace(LIMITS, max_inflation_kpa=120.0)
    wire.engine.limits = lowered
    while frames:
        assert wire.engine.state is LinkState.CONNECTING
        frames = wire.answer(frames[0])
    assert wire.engine.state is LinkState.CONNECTED
    limits = [f.fields for f in wire.sent if f.kind == "LIM"]
    assert limits[-1] == lowered.to_fields()
    # The connect's last step still comes last, and asks for the same rate again.
    assert (wire.sent[-1].kind, wire.sent[-1].fields) == ("RATE", ("50",))
    assert len(limits) == (1 if outstanding == "ID" else 2)


def test_a_refusal_during_the_handshake_drops_the_link_and_retries_later() -> None:
    wire = Wire()
    wire.poll()
    frames = wire.run(wire.engine.opened(0.0))
    while frames and frames[0].kind != "LIM":
        frames = wire.answer(frames[0])
    refusal = p.Frame(frames[0].seq, p.Kind.ERROR, ("RANGE", "limits may only be tightened"))
    wire.answer(frames[0], refusal)
    engine = wire.engine
    assert engine.state is LinkState.DISCONNECTED and "refused LIM" in engine.state_message
    assert "tightened" in engine.state_message and Close(engine.state_message) in wire.events
    assert wire.poll(0.4) == [] and Open() not in engine.poll(wire.now)
    assert engine.poll(wire.now + 0.11) == [Open()]


def test_a_wrong_device_is_named_and_tried_again_after_the_reconnect_period() -> None:
    wire = Wire()
    wire.poll()
    [identify] = wire.run(wire.engine.opened(0.0))
    other = p.Identity("gps-receiver", "2", "1", frozenset()).to_fields()
    wire.answer(identify, p.Frame(identify.seq, p.Kind.OK, other))
    assert "gps-receiver" in wire.engine.state_message
    assert wire.engine.poll(0.49) == [] and wire.engine.poll(0.5) == [Open()]


def test_a_request_from_an_earlier_connection_is_never_sent_on_a_later_one() -> None:
    wire = Wire()
    wire.connect()
    engine = wire.engine
    earlier = engine.connected_generation
    assert earlier is not None
    wire.run(engine.lost("cable pulled", wire.now))
    wire.connect()  # re-opened at once, a new generation
    sent = len(wire.sent)
    stale = Request("INF", ("120.0",), generation=earlier)
    wire.run(engine.submit(stale))
    wire.poll(0.001)
    assert isinstance(stale.future.exception(timeout=0), LinkDown)
    assert "re-established" in str(stale.future.exception(timeout=0))
    assert wire.sent[sent:] == []


def test_a_lost_link_fails_what_was_outstanding_and_queued_and_reopens_at_once() -> None:
    wire = Wire()
    wire.connect()
    first, second = wire.request("INF", "100.0"), wire.request("CLR")
    assert [f.kind for f in wire.poll(0.001)] == ["INF"]
    events = wire.engine.lost("link to test lost: EIO", wire.now)
    wire.run(events)
    assert Close("link to test lost: EIO") in events
    for request in (first, second):
        assert isinstance(request.future.exception(timeout=0), LinkDown)
    assert wire.engine.poll(wire.now) == [Open()]


def test_shutdown_fails_everything_and_never_reopens() -> None:
    wire = Wire()
    wire.connect()
    request = wire.request("CLR")
    wire.run(wire.engine.shutdown())
    assert isinstance(request.future.exception(timeout=0), LinkDown)
    assert wire.engine.poll(100.0) == [] and wire.engine.state is LinkState.DISCONNECTED


def test_a_stop_in_the_middle_of_the_handshake_vents_the_board_before_closing() -> None:
    # A board being identified (after a replug, say) may still hold pressure from before: the
    # handshake's own VENT has not gone yet, and the stopping user's VENT is refused (not
    # connected). The engine sends one itself.
    wire = Wire()
    assert wire.engine.poll(0.0) == [Open()]
    assert [f.kind for f in wire.run(wire.engine.opened(0.0))] == ["ID"]
    events = wire.engine.shutdown(vent=True)
    assert [f.kind for f in wire.run(events)] == ["VENT"]
    assert isinstance(events[-1], Close)  # written before the port closes


def test_a_shutdown_vents_a_handshaking_board_only_when_asked() -> None:
    wire = Wire()
    wire.engine.poll(0.0)
    wire.run(wire.engine.opened(0.0))
    assert wire.run(wire.engine.shutdown()) == []  # the default: no VENT of its own


@pytest.mark.parametrize("state", ["connected", "handshake without vent", "closed"])
def test_a_stop_adds_no_vent_of_its_own_where_none_is_due(state: str) -> None:
    wire = Wire()
    if state == "connected":
        wire.connect()  # the caller's own VENT, which can be answered, is the one
    elif state == "handshake without vent":
        wire.engine.poll(0.0)
        wire.run(wire.engine.opened(0.0))
    vent = state != "handshake without vent"
    assert wire.run(wire.engine.shutdown(vent=vent)) == []


def test_a_port_that_cannot_be_opened_is_tried_again_after_the_reconnect_period() -> None:
    engine = LinkEngine("test", SETTINGS, LIMITS, BOTH)
    assert engine.poll(0.0) == [Open()]
    assert engine.poll(0.1) == []  # opening: not asked twice
    assert engine.next_deadline() == float("inf")
    message = "serial port test does not exist"
    assert engine.open_failed(message, 0.2) == [StateChanged(LinkState.DISCONNECTED, message)]
    assert engine.state_message == message == engine.stats.last_error
    assert engine.next_deadline() == pytest.approx(0.7)
    assert engine.poll(0.69) == [] and engine.poll(0.7) == [Open()]


def test_shutdown_says_stopped_and_supersede_says_why() -> None:
    wire = Wire()
    wire.connect()
    setpoint = wire.request("INF", "10.0")
    wire.request("VENT", urgent=True)
    assert str(setpoint.future.exception(timeout=0)) == "test: INF overtaken by VENT"
    pending = wire.request("CLR")
    wire.run(wire.engine.shutdown())
    assert wire.engine.state_message == "stopped"
    assert str(pending.future.exception(timeout=0)) == "stopped"


def test_a_fresh_engine_has_not_started_and_counts_from_one() -> None:
    engine = LinkEngine("test", SETTINGS, LIMITS, BOTH)
    assert (engine.state, engine.state_message) == (LinkState.DISCONNECTED, "not started")
    assert engine.identity is None and engine.connected_generation is None
    assert engine.generation == 0 and engine.cleared_at_connect == p.Fault(0)
    wire = Wire(engine)
    wire.connect()
    assert wire.sent[0].seq == 1  # PROTOCOL.md section 4: the first frame carries 1
    assert engine.generation == engine.connected_generation == 1
    assert engine.identity is not None and engine.identity.model == "octoboard-fuzz"
    assert engine.state_message == "connected to octoboard-fuzz on test"  # nothing was latched
    wire.run(engine.lost("x", wire.now))
    wire.connect()
    assert engine.generation == 2


def test_unanswered_handshakes_say_what_is_likely_wrong_and_wait_to_retry() -> None:
    wire = Wire()
    wire.poll()
    wire.run(wire.engine.opened(0.0))
    for _ in range(3):
        wire.poll(0.2)
    engine = wire.engine
    assert engine.state_message == (
        "no answer from test at 115200 baud: wrong baud rate, wrong device, or the board is "
        "not powered"
    )
    assert engine.next_deadline() == pytest.approx(wire.now + 0.5)
    assert wire.engine.poll(wire.now + 0.49) == []
    wire.now += 0.5
    wire.connect()  # it answers now
    wire.run(engine.lost("x", wire.now))
    wire.poll()
    [identify] = wire.run(engine.opened(wire.now))
    for _ in range(3):
        wire.poll(0.2)
    assert engine.state_message == (
        "board on test stopped answering (it answered before): frozen, overloaded or restarting"
    )
    wire.now += 0.5
    frames = wire.connect() or wire.sent
    vent = frames[-4]
    assert vent.kind == "VENT"
    wire.run(engine.lost("x", wire.now))
    wire.poll()
    [identify] = wire.run(engine.opened(wire.now))
    [vent] = wire.answer(identify)
    for _ in range(3):
        wire.poll(0.2)
    assert engine.state_message == "test: no answer to VENT after 3 tries (0.20 s each)"


def test_a_reboot_in_the_middle_of_a_read_closes_the_link_and_reopens_it() -> None:
    wire = Wire()
    wire.connect()
    engine = wire.engine
    pending = wire.request("CLR")
    wire.poll(0.001)
    data = b"".join(tel(seq, 5000 + 10 * seq) for seq in range(1, 5))
    events = engine.feed(data, wire.now)
    received = [e for e in events if isinstance(e, TelemetryReceived)]
    assert [e.telemetry.seq for e in received] == [1, 2, 3, 4]
    assert all(e.host_time == wire.now for e in received)
    for restart in (1, 2):
        # The board's clock restarts; the next frames in the same read follow the reboot.
        events = engine.feed(tel(0, 3) + tel(1, 13) + tel(2, 23), wire.now)
        wire.run(events)
        assert Close("board on test restarted: re-identifying") in events
        assert not [e for e in events if isinstance(e, TelemetryReceived)]
        assert engine.stats.restarts == restart
        assert engine.poll(wire.now) == [Open()]  # at once
        wire.connect(asked=True)
        engine.feed(b"".join(tel(seq, 5000 + 10 * seq) for seq in range(1, 3)), wire.now)
    assert str(pending.future.exception(timeout=0)) == "board on test restarted: re-identifying"


def test_every_failed_attempt_to_open_is_reported_even_for_the_same_cause() -> None:
    engine = LinkEngine("test", SETTINGS, LIMITS, BOTH)
    reports = []
    for attempt in range(3):
        assert engine.poll(attempt * 1.0) == [Open()]
        reports += engine.open_failed("serial port test does not exist", attempt * 1.0)
    assert len(reports) == 3


def test_a_state_repeated_is_not_reported_twice() -> None:
    wire = Wire()
    wire.connect()
    assert any(isinstance(e, StateChanged) for e in wire.engine.shutdown())
    assert wire.engine.shutdown() == []  # stopped already, for the same reason


def test_a_wrong_device_is_named_with_its_port() -> None:
    wire = Wire()
    wire.poll()
    [identify] = wire.run(wire.engine.opened(0.0))
    other = p.Identity("gps-receiver", "2", "1", frozenset()).to_fields()
    wire.answer(identify, p.Frame(identify.seq, p.Kind.OK, other))
    assert wire.engine.state_message == (
        "device on test identifies as 'gps-receiver' with lines none; expected 'octoboard*' "
        "with INF+VAC: check the 'port' parameter"
    )
