"""The host link and a board's own contact decisions (docs/PROTOCOL.md section 15): the CON frame,
the ID's features field, the SEALED status bit; and a board without them, as before."""

from __future__ import annotations

import pytest
from helpers import ROOT
from link_wire import Wire

from octogripper_ros.link import ContactReceived, ContactReport, LinkState
from octogripper_ros.link import wire as p
from octogripper_ros.link.contact_report import DECISIONS, RULES
from octogripper_ros.task.contact import ContactEventKind, ContactRule

BOTH = frozenset({"INF", "VAC"})
SEALED = ContactReport(1, 4007, "SEALED", "DROP", 4001, -60.0, -64.3, -4.3, 2)


def identified(features: frozenset[str]) -> Wire:
    """A connected link to a board whose ID names `features` (none: an ID of five fields)."""
    wire = Wire()
    identity = p.Identity("octoboard-test", "1.1.0", "1", BOTH, features).to_fields()
    assert len(identity) == (6 if features else 5)
    wire.engine.poll(wire.now)
    frames = wire.run(wire.engine.opened(wire.now))
    while frames:
        reply = p.Frame(frames[0].seq, p.Kind.OK, identity) if frames[0].kind == "ID" else None
        frames = wire.answer(frames[0], reply)
    assert wire.engine.state is LinkState.CONNECTED, wire.engine.state_message
    return wire


def reports(wire: Wire) -> list[ContactReport]:
    return [e.report for e in wire.events if isinstance(e, ContactReceived)]


def feed(wire: Wire, *frames: p.Frame) -> None:
    wire.run(wire.engine.feed(b"".join(p.encode(f) for f in frames), wire.now))


def test_the_protocol_words_are_the_detectors() -> None:
    assert [d.lower() for d in DECISIONS] == [k.value for k in ContactEventKind]
    assert [r.lower() for r in RULES] == [r.value for r in ContactRule]


@pytest.mark.parametrize(
    "frame",
    [
        "$0,CON,3512,READY,SETTLED,3411,-60.1,-60.1,0.0,101*2A28\n",
        "$3,CON,2081,SEALED,PULL_DOWN,2080,,-76.9,-8.4,2*D571\n",
    ],
)
def test_the_documented_frames_read_back_to_themselves(frame: str) -> None:
    (parsed,) = p.FrameDecoder().feed(frame.encode())
    report = ContactReport.from_frame(parsed)
    assert p.encode(report.to_frame()).decode() == frame
    assert frame.rstrip("\n") in (ROOT / "docs" / "PROTOCOL.md").read_text()


def test_a_board_with_the_feature_has_its_decisions_surfaced_in_order() -> None:
    wire = identified(frozenset({"CON"}))
    assert wire.engine.identity is not None and wire.engine.identity.features == {"CON"}
    ready = ContactReport(0, 3512, "READY", "SETTLED", 3411, -60.1, -60.1, 0.0, 101)
    lost = ContactReport(4, 5012, "LOST", "RISE", 5003, -60.0, -71.5, 8.4, 3)
    feed(wire, ready.to_frame(), SEALED.to_frame(), SEALED.to_frame(), lost.to_frame())
    assert reports(wire) == [ready, SEALED, lost]  # the repeat ignored
    stats = wire.engine.stats
    assert (stats.contact_frames, stats.contact_lost, stats.contact_ignored) == (3, 2, 1)


def test_an_older_board_without_the_feature_still_connects_and_its_con_is_ignored() -> None:
    wire = identified(frozenset())
    assert wire.engine.identity is not None and wire.engine.identity.features == frozenset()
    feed(wire, SEALED.to_frame())
    assert reports(wire) == [] and wire.engine.stats.contact_ignored == 1


def test_features_a_host_does_not_know_are_no_reason_to_refuse_a_board() -> None:
    wire = identified(frozenset({"CON", "XYZ"}))
    feed(wire, SEALED.to_frame())
    assert reports(wire) == [SEALED]


def test_nothing_is_surfaced_before_the_handshake_ends() -> None:
    wire = Wire()
    wire.engine.poll(wire.now)
    wire.run(wire.engine.opened(wire.now))  # ID on the wire, unanswered
    feed(wire, SEALED.to_frame())
    assert reports(wire) == [] and wire.engine.stats.contact_ignored == 1


@pytest.mark.parametrize(
    "fields",
    [
        ("4007", "SEALED", "DROP", "4001", "-60.0", "-64.3", "-4.3"),  # 7 fields
        ("4007", "STUCK", "DROP", "4001", "-60.0", "-64.3", "-4.3", "2"),
        ("4007", "SEALED", "GUESS", "4001", "-60.0", "-64.3", "-4.3", "2"),
        ("-1", "SEALED", "DROP", "4001", "-60.0", "-64.3", "-4.3", "2"),
        ("4007", "SEALED", "DROP", "4001", "-60.0", "nan", "-4.3", "2"),
        ("4007", "SEALED", "DROP", "4001", "-60.0", "-64.3", "-4.3", "2.5"),
    ],
)
def test_a_malformed_contact_frame_is_counted_and_changes_nothing(fields: tuple) -> None:
    wire = identified(frozenset({"CON"}))
    before = wire.engine.decoder.stats.rejected_malformed
    feed(wire, p.Frame(1, p.Kind.CONTACT, fields))
    assert reports(wire) == []
    assert wire.engine.decoder.stats.rejected_malformed == before + 1
    assert wire.engine.state is LinkState.CONNECTED
    feed(wire, SEALED.to_frame())  # the next good one is taken
    assert reports(wire) == [SEALED]


@pytest.mark.parametrize(
    "fields",
    [
        ("ID", "octoboard-x", "1", "1"),
        ("ID", "octoboard-x", "1", "1", "INF+VAC", "CON", "more"),
    ],
)
def test_an_identity_of_other_than_five_or_six_fields_is_refused(fields: tuple) -> None:
    with pytest.raises(p.ProtocolError, match="features"):
        p.Identity.from_fields(fields)


def test_the_sealed_bit_reads_as_a_status_bit() -> None:
    tel = p.Telemetry(1, 10, 0.0, -75.0, p.Status.VACUUM_ON | p.Status.SEALED, p.Fault(0))
    assert p.Telemetry.from_frame(tel.to_frame()).status & p.Status.SEALED
    assert tel.to_frame().fields[3] == "12"


def test_a_counter_that_jumps_costs_no_real_decision_after_it() -> None:
    # Red team: one CON with seq 30 000 made the next ~30 000 real ones look old, dropped
    # silently, and counted 29 999 lost.
    wire = identified(frozenset({"CON"}))

    def at(seq: int, ms: int) -> ContactReport:
        return ContactReport(seq, ms, "SEALED", "DROP", ms - 5, -60.0, -64.3, -4.3, 2)

    real = [at(s, 2000 + 100 * s) for s in range(1, 6)]
    feed(wire, at(0, 1000).to_frame(), at(30000, 1001).to_frame(), *(r.to_frame() for r in real))
    assert reports(wire)[2:] == real
    assert wire.engine.stats.contact_lost == 0


def test_a_decision_from_before_the_last_on_the_board_clock_is_a_replay() -> None:
    wire = identified(frozenset({"CON"}))
    later = ContactReport(5, 9000, "LOST", "RISE", 8990, -60.0, -71.5, 8.4, 3)
    replay = ContactReport(6, 4007, "SEALED", "DROP", 4001, -60.0, -64.3, -4.3, 2)
    feed(wire, later.to_frame(), replay.to_frame())
    assert reports(wire) == [later]
    assert wire.engine.stats.contact_ignored == 1
