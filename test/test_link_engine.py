"""The LinkEngine's rules, one at a time, through its public API and an injected clock."""

from __future__ import annotations

import pytest
from fuzz_harness import board_answer, frames_written

from octogripper_ros import protocol as p
from octogripper_ros.link import (
    BoardLimits,
    LinkLost,
    LinkSettings,
    LinkState,
    NoAnswer,
    RequestRefused,
    Superseded,
)
from octogripper_ros.link_engine import (
    Close,
    Event,
    LinkEngine,
    Open,
    Request,
    StateChanged,
    TelemetryReceived,
)

SETTINGS = LinkSettings(ack_timeout_s=0.2, retries=2, reconnect_period_s=0.5, publish_rate_hz=50)
LIMITS = BoardLimits(200.0, 900.0, 30.0, 400.0)
BOTH = frozenset({"INF", "VAC"})


def tel(seq: int, ms: int) -> bytes:
    return p.encode(p.Telemetry(seq, ms, 1.0, 0.0, p.Status(0), p.Fault(0)).to_frame())


class Wire:
    """A board at the other end of an engine, answering by hand."""

    def __init__(self, engine: LinkEngine | None = None) -> None:
        self.engine = engine or LinkEngine("test", SETTINGS, LIMITS, BOTH)
        self.now = 0.0
        self.sent: list[p.Frame] = []
        self.events: list[Event] = []

    def run(self, events: list[Event]) -> list[p.Frame]:
        self.events += events
        frames = frames_written(events)
        self.sent += frames
        return frames

    def poll(self, dt: float = 0.0) -> list[p.Frame]:
        self.now += dt
        return self.run(self.engine.poll(self.now))

    def answer(self, frame: p.Frame, reply: p.Frame | None = None) -> list[p.Frame]:
        data = p.encode(reply or board_answer(frame))
        return self.run(self.engine.feed(data, self.now))

    def connect(self, asked: bool = False) -> list[p.Frame]:
        """Open when the engine asks (`asked`: it has already) and answer the handshake."""
        assert asked or self.engine.poll(self.now) == [Open()]
        first = len(self.sent)
        frames = self.run(self.engine.opened(self.now))
        while frames:
            frames = self.answer(frames[0])
        assert self.engine.state is LinkState.CONNECTED, self.engine.state_message
        return self.sent[first:]

    def request(self, kind: str, *fields: str, urgent: bool = False) -> Request:
        generation = self.engine.connected_generation
        assert generation is not None
        request = Request(kind, fields, generation=generation, urgent=urgent)
        self.engine.submit(request)
        return request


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
    engine.submit(stale)
    wire.poll(0.001)
    assert isinstance(stale.future.exception(timeout=0), LinkLost)
    assert "re-established" in str(stale.future.exception(timeout=0))
    assert wire.sent[sent:] == []


def test_a_lost_link_fails_what_was_outstanding_and_queued_and_reopens_at_once() -> None:
    wire = Wire()
    wire.connect()
    first, second = wire.request("INF", "100.0"), wire.request("CLR")
    assert [f.kind for f in wire.poll(0.001)] == ["INF"]
    events = wire.engine.lost("link to test lost: EIO", wire.now)
    assert Close("link to test lost: EIO") in events
    for request in (first, second):
        assert isinstance(request.future.exception(timeout=0), LinkLost)
    assert wire.engine.poll(wire.now) == [Open()]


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


def test_shutdown_fails_everything_and_never_reopens() -> None:
    wire = Wire()
    wire.connect()
    request = wire.request("CLR")
    wire.engine.shutdown()
    assert isinstance(request.future.exception(timeout=0), LinkLost)
    assert wire.engine.poll(100.0) == [] and wire.engine.state is LinkState.DISCONNECTED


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


def test_shutdown_says_stopped_and_supersede_says_why() -> None:
    wire = Wire()
    wire.connect()
    setpoint = wire.request("INF", "10.0")
    wire.request("VENT", urgent=True)
    assert str(setpoint.future.exception(timeout=0)) == "test: INF overtaken by VENT"
    pending = wire.request("CLR")
    wire.engine.shutdown()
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


def test_only_a_connected_link_has_a_generation_to_issue_requests_on() -> None:
    wire = Wire()
    wire.poll()
    wire.run(wire.engine.opened(0.0))
    assert wire.engine.state is LinkState.CONNECTING
    assert wire.engine.connected_generation is None
    early = Request("INF", ("10.0",), generation=wire.engine.generation)
    wire.engine.submit(early)  # during the handshake: refused, not queued behind it
    error = early.future.exception(timeout=0)
    assert isinstance(error, LinkLost)
    assert str(error) == "test: link is connecting: identifying the board on test"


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
        assert Close("board on test restarted: re-identifying") in events
        assert not [e for e in events if isinstance(e, TelemetryReceived)]
        assert engine.stats.restarts == restart
        assert engine.poll(wire.now) == [Open()]  # at once
        wire.connect(asked=True)
        engine.feed(b"".join(tel(seq, 5000 + 10 * seq) for seq in range(1, 3)), wire.now)
    assert str(pending.future.exception(timeout=0)) == "board on test restarted: re-identifying"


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


def test_telemetry_drops_add_up() -> None:
    wire = Wire()
    wire.connect()
    for seq in (1, 3, 7):  # one dropped, then three
        wire.engine.feed(tel(seq, 5000 + 10 * seq), wire.now)
    assert wire.engine.stats.telemetry_dropped == 4
