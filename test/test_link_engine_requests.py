"""The LinkEngine's request rules (tries, vent first, heartbeats, refusals), through its public
API and an injected clock."""

from __future__ import annotations

import pytest
from link_wire import BOTH, LIMITS, SETTINGS, Wire, tel

from octogripper_ros.link import (
    LinkDown,
    LinkEngine,
    LinkSettings,
    LinkState,
    NoAnswer,
    Open,
    Request,
    RequestRefused,
    Superseded,
)
from octogripper_ros.link import wire as p


def test_three_unanswered_tries_fail_the_request_and_lose_the_link() -> None:
    wire = Wire()
    wire.connect()
    request = wire.request("VAC", "-60.0")
    assert [f.kind for f in wire.poll(0.001)] == ["VAC"]
    assert [f.kind for f in wire.poll(0.2)] == ["VAC"]  # resent under a new seq
    assert [f.kind for f in wire.poll(0.2)] == ["VAC"]
    assert len({f.seq for f in wire.sent[-3:]}) == 3
    assert wire.poll(0.2) == []
    assert isinstance(request.future.exception(timeout=0), NoAnswer)
    assert wire.engine.state is LinkState.DISCONNECTED
    assert "stopped answering" in wire.engine.state_message
    assert wire.engine.stats.timeouts == 3 and wire.engine.stats.retries == 2


def test_vent_goes_out_at_once_while_a_setpoint_is_outstanding_and_supersedes_it() -> None:
    wire = Wire()
    wire.connect()
    inflate = wire.request("INF", "200.0")
    [inf] = wire.poll(0.001)
    queued = wire.request("VAC", "-80.0")
    vent = wire.request("VENT", urgent=True)
    assert [f.kind for f in wire.poll(0.0)] == ["VENT"]  # same instant: no waiting for INF
    for request in (inflate, queued):
        assert isinstance(request.future.exception(timeout=0), Superseded)
    assert wire.answer(inf) == []  # the late answer to INF is stale, and nothing follows it
    assert wire.engine.stats.stale_frames == 1
    wire.answer(wire.sent[-1])
    assert vent.future.result(timeout=0).fields == ("VENT",)
    assert [f.kind for f in wire.sent].count("INF") == 1  # never resent after the vent
    assert wire.engine.stats.superseded == 2


def test_vent_lets_other_requests_through_after_it() -> None:
    wire = Wire()
    wire.connect()
    clear = wire.request("CLR")
    [first_try] = wire.poll(0.001)
    off = wire.request("VAC", "0.0")  # the vent's own direction: not dropped
    rate = wire.request("RATE", "10")
    wire.request("VENT", urgent=True)
    [vent] = wire.poll(0.0)
    assert vent.kind == "VENT"
    [retry] = wire.answer(vent)
    assert retry.kind == "CLR" and retry.seq != first_try.seq  # resent (idempotent)
    assert [f.kind for f in wire.answer(retry)] == ["VAC"]
    assert [f.kind for f in wire.answer(wire.sent[-1])] == ["RATE"]
    wire.answer(wire.sent[-1])
    assert clear.future.result(timeout=0).fields == ("CLR", "00")
    assert off.future.result(timeout=0).fields == ("VAC", "0.0")
    assert rate.future.done() and wire.engine.stats.superseded == 0


def test_heartbeat_only_when_idle_and_never_before_the_link_is_up() -> None:
    wire = Wire()
    wire.now = 1.0
    assert wire.engine.poll(wire.now) == [Open()]  # asks for the port, writes nothing
    wire.connect(asked=True)
    assert wire.poll(0.05) == []
    assert wire.engine.next_deadline() == pytest.approx(wire.now + 0.05)
    [heartbeat] = wire.poll(0.06)
    assert heartbeat.kind == "HB"
    assert wire.poll(0.1) == []  # outstanding: no second one
    assert wire.answer(heartbeat) == []
    assert wire.engine.next_deadline() == pytest.approx(wire.now)  # HB sent 0.1 s ago


def test_requests_that_cannot_be_framed_fail_at_once() -> None:
    wire = Wire()
    wire.connect()
    bad = wire.request("INF", "1,0")
    assert "cannot send" in str(bad.future.exception(timeout=0))
    assert wire.poll(0.001) == []


def test_next_deadline_says_when_poll_has_work() -> None:
    wire = Wire()
    assert wire.engine.next_deadline() == 0.0  # open at once
    wire.connect()
    engine = wire.engine
    assert engine.next_deadline() == pytest.approx(wire.now + SETTINGS.heartbeat_period_s)
    wire.request("CLR")
    assert engine.next_deadline() == -float("inf")  # queued: now
    wire.poll(0.01)
    assert engine.next_deadline() == pytest.approx(wire.now + SETTINGS.ack_timeout_s)
    wire.run(engine.lost("cable pulled", wire.now))
    assert engine.next_deadline() == wire.now  # re-open at once
    engine.shutdown()
    assert engine.next_deadline() == float("inf")


def test_only_a_connected_link_has_a_generation_to_issue_requests_on() -> None:
    wire = Wire()
    wire.poll()
    wire.run(wire.engine.opened(0.0))
    assert wire.engine.state is LinkState.CONNECTING
    assert wire.engine.connected_generation is None
    early = Request("INF", ("10.0",), generation=wire.engine.generation)
    wire.run(wire.engine.submit(early))  # during the handshake: refused, not queued behind it
    error = early.future.exception(timeout=0)
    assert isinstance(error, LinkDown)
    assert str(error) == "test: link is connecting: identifying the board on test"


def test_refusals_are_counted_and_name_the_code_and_the_text() -> None:
    wire = Wire()
    wire.connect()
    answers = [
        ("RANGE", "too high"),
        ("FAULT",),
        (),
    ]
    for fields in answers:
        request = wire.request("INF", "10.0")
        [frame] = wire.poll(0.001)
        wire.answer(frame, p.Frame(frame.seq, p.Kind.ERROR, fields))
        error = request.future.exception(timeout=0)
        assert isinstance(error, RequestRefused)
        assert error.code == (fields[0] if fields else "?")
    assert str(error) == "board on test refused INF: ?"
    assert wire.engine.stats.refused == 3


def test_a_refusal_text_with_a_comma_in_it_is_read_whole() -> None:
    # PROTOCOL.md forbids ',' in the text; a board that sends one anyway (the reference firmware
    # once did) splits it into fields, and the reason must not be cut at the first.
    wire = Wire()
    wire.connect()
    request = wire.request("INF", "10.0")
    [frame] = wire.poll(0.001)
    reason = ("RANGE", "max", " ramp and dwell must be above 0")
    wire.answer(frame, p.Frame(frame.seq, p.Kind.ERROR, reason))
    error = request.future.exception(timeout=0)
    assert isinstance(error, RequestRefused) and error.code == "RANGE"
    assert str(error) == "board on test refused INF: RANGE max, ramp and dwell must be above 0"


def test_a_request_resent_after_a_vent_gets_all_its_tries_again() -> None:
    wire = Wire()
    wire.connect()
    clear = wire.request("CLR")
    wire.poll(0.001)
    wire.poll(0.2)  # its second try
    wire.request("VENT", urgent=True)
    [vent] = wire.poll(0.0)
    [again] = wire.answer(vent)
    assert again.kind == "CLR"
    assert [f.kind for f in wire.poll(0.2)] == ["CLR"]
    assert [f.kind for f in wire.poll(0.2)] == ["CLR"]  # three tries after the vent
    assert not clear.future.done()
    assert wire.poll(0.2) == [] and isinstance(clear.future.exception(timeout=0), NoAnswer)


def test_a_vent_drops_setpoints_it_cannot_read_and_keeps_zero_ones() -> None:
    wire = Wire()
    wire.connect()
    wire.request("CLR")
    wire.poll(0.001)  # outstanding: the rest waits in the queue
    odd, empty = wire.request("INF", "abc"), wire.request("VAC")
    zero, negative_zero = wire.request("INF", "0.0"), wire.request("VAC", "-0.0")
    wire.request("VENT", urgent=True)
    for request in (odd, empty):
        assert isinstance(request.future.exception(timeout=0), Superseded)
    assert not zero.future.done() and not negative_zero.future.done()


def test_a_heartbeat_is_due_exactly_one_period_after_the_last_frame() -> None:
    settings = LinkSettings(heartbeat_period_s=0.125, ack_timeout_s=0.25)
    wire = Wire(LinkEngine("test", settings, LIMITS, BOTH))
    wire.now = 1.0
    wire.connect()
    assert wire.poll(0.0625) == []
    [heartbeat] = wire.poll(0.0625)  # now - last sent == 0.125 exactly
    assert heartbeat.kind == "HB"
    wire.request("VENT", urgent=True)
    [vent] = wire.poll(0.0)
    assert vent.kind == "VENT" and wire.answer(vent) == []  # the HB is not sent again


def test_telemetry_drops_add_up() -> None:
    wire = Wire()
    wire.connect()
    for seq in (1, 3, 7):  # one dropped, then three
        wire.engine.feed(tel(seq, 5000 + 10 * seq), wire.now)
    assert wire.engine.stats.telemetry_dropped == 4
