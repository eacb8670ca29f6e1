"""Board-level behaviour through the real serial path, for both boards: the simulated board and
the reference firmware on an emulated ATmega2560 (docs/PROTOCOL.md sections 5, 7, 9, 11).

Each test starts from a rebooted board on a vented rig. Timing is read from the boards' own
telemetry clock where it matters, so a loaded machine slows a test down but does not fail it.
"""

from __future__ import annotations

import itertools
import random
import statistics
import time
from collections.abc import Iterator

import pytest
from board_corpus import FIELD_EDGES, corpus, reference_decode
from board_rig import (
    BoardUnderTest,
    FirmwareUnderTest,
    Reading,
    SimUnderTest,
    WireHost,
    fresh_start,
    wired,
)

from octogripper_ros.link import wire as p
from octogripper_ros.sim.board import SimBoard
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import GripperParams, SimWorld

INFLATING, VACUUM_ON, VENTED = p.Status.INFLATING, p.Status.VACUUM_ON, p.Status.VENTED
ARMED = p.Status.WATCHDOG_ARMED


@pytest.fixture(scope="module", params=["sim", "firmware"])
def rig(request: pytest.FixtureRequest) -> Iterator[tuple[BoardUnderTest, WireHost]]:
    board = SimUnderTest() if request.param == "sim" else FirmwareUnderTest()
    with wired(board) as rig:
        yield rig


@pytest.fixture
def host(rig: tuple[BoardUnderTest, WireHost]) -> WireHost:
    board, wire = rig
    fresh_start(board, wire)
    return wire


HELD_KPA = 120.0  # the flood case's setpoint

# The watchdog of the cases that are not about it: a test process starved past 500 ms on a
# loaded machine (the suite beside other jobs) latched WATCHDOG, and CLR then answered it too.
QUIET_WATCHDOG_MS = "2000"


def ok(host: WireHost, kind: str, *fields: str) -> tuple[str, ...]:
    answer = host.request(kind, *fields)
    assert answer.kind == "OK", f"{kind} {fields}: {answer}"
    return answer.fields


def refused(host: WireHost, kind: str, *fields: str) -> str:
    answer = host.request(kind, *fields)
    assert answer.kind == "ERR", f"{kind} {fields} was accepted: {answer}"
    return answer.fields[0]


def rate_hz(tels: list[Reading]) -> float:
    """The board's TEL rate by its own clock: 1 / the median interval between frames. Not
    count / span: the simulated board's clock is the wall's, and a thread starved on a loaded
    machine owes at most 4 periods, so a stall is a gap that count / span would take for a
    slower rate. The margin this needs: fewer than half the intervals disturbed."""
    intervals = [b.board_time_ms - a.board_time_ms for a, b in itertools.pairwise(tels)]
    return 1000.0 / statistics.median(intervals)


def test_streams_from_boot_vented_and_unarmed(host: WireHost) -> None:
    mark = host.mark()
    time.sleep(0.5)  # nothing sent: the board streams on its own
    tels = host.telemetry_since(mark)
    assert all(t.status == VENTED and t.faults == 0 for t in tels)
    assert 95.0 <= rate_hz(tels) <= 105.0  # 100 Hz from boot
    assert all(p.seq_distance(b.seq, a.seq) == 1 for a, b in itertools.pairwise(tels))


def test_handshake_answers_as_documented(host: WireHost) -> None:
    ident = p.Identity.from_fields(ok(host, "ID"))
    assert ident.model.startswith("octoboard")
    assert (ident.protocol, ident.lines) == ("1", frozenset({"INF", "VAC"}))
    host.wait_telemetry(lambda t: t.status == VENTED | ARMED, 1.0, "armed by the ID frame")
    assert ok(host, "VENT") == ("VENT",)
    assert ok(host, "LIM", "250", "1000", "120", "500") == ("LIM", "250", "1000", "120", "500")
    assert ok(host, "CLR") == ("CLR", "00")
    assert ok(host, "RATE", "100") == ("RATE", "100")


def test_telemetry_follows_rate(host: WireHost) -> None:
    ok(host, "RATE", "50")
    mark = host.mark()
    host.heartbeat_for(0.8)
    tels = host.telemetry_since(mark)[1:]
    assert 48.0 <= rate_hz(tels) <= 52.0
    assert all(p.seq_distance(b.seq, a.seq) == 1 for a, b in itertools.pairwise(tels))
    ok(host, "RATE", "0")
    mark = host.mark()
    host.heartbeat_for(0.3)
    assert host.telemetry_since(mark)[1:] == []  # at most one was already on its way
    mark = host.mark()
    ok(host, "RATE", "200")  # restarts the schedule: a frame follows at once
    host.heartbeat_for(0.4)
    assert 190.0 <= rate_hz(host.telemetry_since(mark)) <= 210.0


def test_setpoint_ramps_at_the_limit_and_falls_at_once(host: WireHost) -> None:
    ok(host, "LIM", "250", "200", "120", QUIET_WATCHDOG_MS)  # 200 kPa/s
    mark = host.mark()
    assert ok(host, "INF", "100.0") == ("INF", "100.0")
    host.heartbeat_for(0.8)
    frames = host.since(mark)
    answered = next(
        i for i, r in enumerate(frames) if r.frame.kind == "OK" and r.frame.fields[:1] == ("INF",)
    )
    # Every TEL the board sent after its answer (not "after the first two": a loaded host or
    # emulation lets more than two TEL through between the request and the answer).
    tels = [Reading.of(r.frame) for r in frames[answered:] if r.frame.kind == "TEL"]
    assert tels and all(t.status & INFLATING for t in tels)

    def first_over(kpa: float) -> int:
        return next(t.board_time_ms for t in tels if t.inflation_kpa >= kpa)

    # 20 -> 80 kPa at 200 kPa/s takes 0.3 s; the supply alone would do it in ~15 ms.
    trace = [(t.board_time_ms, t.inflation_kpa) for t in tels]
    assert 270 <= first_over(80.0) - first_over(20.0) <= 400, trace
    assert abs(tels[-1].inflation_kpa - 100.0) < 4.0, trace
    mark = host.mark()
    ok(host, "INF", "0.0")
    host.heartbeat_for(0.3)
    assert host.telemetry_since(mark)[-1].inflation_kpa < 5.0  # venting is never ramped


def test_vacuum_on_and_off(host: WireHost) -> None:
    assert ok(host, "VAC", "-80.0") == ("VAC", "-80.0")
    host.heartbeat_for(1.0)
    tel = host.latest_telemetry()
    assert tel.status & VACUUM_ON and tel.vacuum_kpa < -50.0  # open suckers: near -60
    ok(host, "VAC", "0.0")
    host.heartbeat_for(0.3)
    tel = host.latest_telemetry()
    assert tel.status == VENTED | ARMED and tel.vacuum_kpa > -3.0


def test_refused_requests_change_nothing(host: WireHost) -> None:
    ok(host, "LIM", "250", "1000", "120", QUIET_WATCHDOG_MS)
    ok(host, "INF", "120.0")
    assert refused(host, "LIM", "100", "1000", "120", "500") == "RANGE"  # setpoint above it
    assert refused(host, "LIM", "301", "1000", "120", "500") == "RANGE"  # past the firmware's
    assert refused(host, "LIM", "250", "6000", "120", "500") == "RANGE"
    assert refused(host, "LIM", "250", "1000", "121", "500") == "RANGE"
    assert refused(host, "LIM", "250", "1000", "120", "49") == "RANGE"
    assert refused(host, "LIM", "0", "1000", "120", "500") == "RANGE"
    assert refused(host, "INF", "301.0") == "RANGE"
    assert refused(host, "INF", "260.0") == "RANGE"  # above LIM's 250
    assert refused(host, "INF", "-1.0") == "RANGE"
    assert refused(host, "VAC", "-85.0") == "RANGE"
    assert refused(host, "VAC", "1.0") == "RANGE"
    assert refused(host, "RATE", "2001") == "RANGE"
    assert refused(host, "INF", "abc") == "ARGS"
    assert refused(host, "INF") == "ARGS"
    assert refused(host, "HB", "1") == "ARGS"
    assert refused(host, "NOPE") == "UNKNOWN"
    assert refused(host, "OK") == "UNKNOWN"
    host.heartbeat_for(0.6)
    tel = host.latest_telemetry()
    assert tel.status == INFLATING | ARMED and abs(tel.inflation_kpa - 120.0) < 4.0
    # A second LIM may relax back to the built-in limits.
    ok(host, "LIM", "200", "500", "60", "500")
    ok(host, "LIM", "300", "5000", "120", "10000")
    assert ok(host, "INF", "280.0") == ("INF", "280.0")


def test_watchdog_vents_when_the_host_stops(host: WireHost) -> None:
    # 500 ms, the default: at 200 a test process starved between two heartbeats (0.1 s apart)
    # tripped it before the silence this test makes.
    ok(host, "LIM", "250", "1000", "120", "500")
    ok(host, "INF", "100.0")
    ok(host, "VAC", "-80.0")
    host.heartbeat_for(0.6)
    mark = host.mark()
    last = host.wait_answer(host.send("HB"), start=mark)  # the last frame the board hears
    tripped = host.wait_telemetry(lambda t: t.faults & p.Fault.WATCHDOG, 2.0, "WATCHDOG latched")
    assert tripped.status == VENTED  # disarmed, both setpoints zero
    silence = host.wait_telemetry(lambda t: t.faults & p.Fault.WATCHDOG, 0.1, "trip", start=0)
    assert silence.board_time_ms - host_board_time(host, last) >= 500
    host.wait_telemetry(lambda t: t.inflation_kpa < 5.0 and t.vacuum_kpa > -5.0, 2.0, "vented")
    assert refused(host, "INF", "50.0") == "FAULT"
    assert refused(host, "VAC", "-80.0") == "FAULT"
    assert ok(host, "INF", "0.0") == ("INF", "0.0")  # the safe direction is always allowed
    host.wait_telemetry(lambda t: t.status == VENTED | ARMED, 1.0, "re-armed, fault latched")
    assert ok(host, "CLR") == ("CLR", "02")
    assert ok(host, "CLR") == ("CLR", "00")
    assert ok(host, "INF", "50.0") == ("INF", "50.0")


def host_board_time(host: WireHost, answer: object) -> int:
    """Board time of the last telemetry frame decoded before `answer` arrived."""
    frames = host.since(0)
    index = frames.index(answer)  # type: ignore[arg-type]
    tels = [r.frame for r in frames[:index] if r.frame.kind == "TEL"]
    return Reading.of(tels[-1]).board_time_ms


def test_dwell_vents_the_inflation_line_only(host: WireHost) -> None:
    ok(host, "LIM", "250", "5000", "0.5", QUIET_WATCHDOG_MS)
    ok(host, "VAC", "-80.0")
    mark = host.mark()
    ok(host, "INF", "100.0")
    host.heartbeat_for(1.1)
    tels = host.telemetry_since(mark)
    over = next(t for t in tels if t.inflation_kpa > 20.0)
    trip = next(t for t in tels if t.faults & p.Fault.DWELL)
    assert 480 <= trip.board_time_ms - over.board_time_ms <= 600
    assert not trip.status & INFLATING and trip.status & VACUUM_ON  # vacuum untouched
    assert tels[-1].inflation_kpa < 15.0 and tels[-1].vacuum_kpa < -40.0
    assert refused(host, "INF", "100.0") == "FAULT"
    assert ok(host, "CLR") == ("CLR", "10")


def test_a_reboot_forgets_rate_limits_setpoints_and_the_watchdog(
    rig: tuple[BoardUnderTest, WireHost], host: WireHost
) -> None:
    board, _ = rig
    ok(host, "RATE", "50")
    ok(host, "LIM", "250", "1000", "120", "500")
    ok(host, "INF", "150.0")
    host.heartbeat_for(1.2)
    before = host.latest_telemetry()
    assert before.board_time_ms > 1000 and before.status == INFLATING | ARMED
    first = fresh_start(board, host)
    after = Reading.of(first.frame)
    # What the driver keys its reboot detection on: the board clock more than 1 s back.
    assert before.board_time_ms - after.board_time_ms > 1000 and after.seq <= 2
    mark = host.mark()
    time.sleep(0.5)
    tels = host.telemetry_since(mark)
    assert 95.0 <= rate_hz(tels) <= 105.0  # RATE forgotten: 100 Hz again
    assert all(t.status == VENTED and t.faults == 0 for t in tels)  # vented, unarmed
    assert ok(host, "INF", "280.0") == ("INF", "280.0")  # LIM forgotten: the built-in 300


def test_hostile_frames_are_never_answered_and_never_arm_the_watchdog(host: WireHost) -> None:
    pieces = corpus(random.Random(12), 240, first_seq=100)
    damaged = b"".join(piece.data for piece in pieces if "clean" not in piece.kind)
    decodable, _ = reference_decode(damaged)
    junk = b"".join(piece.data for piece in pieces if piece.kind.startswith(("flip", "cut")))
    # Only damaged frames: nothing decodes, nothing is answered, the watchdog stays disarmed.
    mark = host.mark()
    host.write(junk + b"\n")
    time.sleep(0.4)
    assert reference_decode(junk + b"\n")[0] == []
    assert [r for r in host.since(mark) if r.frame.kind != "TEL"] == []
    assert host.latest_telemetry().status == VENTED
    # The whole corpus, in batches a host could send: exactly the decodable frames answered.
    expected, stats = reference_decode(b"".join(piece.data for piece in pieces))
    assert stats.rejected > 60 and len(expected) > 60 and decodable
    mark = host.mark()
    for i in range(0, len(pieces), 8):
        batch = b"".join(piece.data for piece in pieces[i : i + 8]) + b"\n"
        sent = host.mark()
        host.write(batch)
        for frame in reference_decode(batch)[0]:
            host.wait_answer(frame.seq, 2.0, sent)
    answers = [r.frame for r in host.since(mark) if r.frame.kind in ("OK", "ERR")]
    assert [a.seq for a in answers] == [f.seq for f in expected]
    for request, answer in zip(expected, answers, strict=True):
        harmless_ok = request.kind in ("HB", "CLR", "ID", "VENT", "INF", "VAC", "RATE")
        if answer.kind == "OK":
            assert harmless_ok and answer.fields[0] == request.kind
        else:
            assert answer.fields[0] in ("UNKNOWN", "ARGS"), (request, answer)
    assert ok(host, "HB") == ("HB",)


def test_a_flood_at_wire_speed_keeps_the_loop_the_telemetry_and_whole_frames(
    rig: tuple[BoardUnderTest, WireHost], host: WireHost
) -> None:
    # Answers are longer than requests: 0.5 s of back-to-back HB is more than the line can
    # answer. The board must drop (and count) what it cannot send, never stall its loop.
    board, _ = rig
    ok(host, "LIM", "250", "1000", "120", "500")
    # 120 kPa: where the firmware's on-off valves hold within 3 kPa (test_firmware_board); at
    # 100 kPa half a fill step is their resolution and one reading of 95.0 was seen.
    ok(host, "INF", f"{HELD_KPA:.1f}")
    host.heartbeat_for(0.8)
    ok(host, "HB")  # answers come in order: every earlier one is in
    rejected = host.decoder.stats.rejected
    mark = host.mark()
    sent = host.flood("HB", 0.5)
    for _ in range(20):  # the first answers after the flood may find the ring full too; a
        sent.append(host.send("HB"))  # heartbeat well inside the watchdog's 500 ms meanwhile
        try:
            host.wait_answer(sent[-1], 0.25, mark)
            break
        except AssertionError:
            continue
    else:
        raise AssertionError("no answer after the flood")
    frames = host.since(mark)
    answered = [r.frame for r in frames if r.frame.kind in ("OK", "ERR")]
    assert all(a.kind == "OK" and a.fields == ("HB",) for a in answered)
    seqs = [a.seq for a in answered]
    assert seqs == sorted(set(seqs)) and set(seqs) <= set(sent)  # in order, once each
    assert host.decoder.stats.rejected == rejected  # every frame sent went out whole
    assert len(seqs) + board.answers_dropped() == len(sent)  # each unanswered one counted
    host.heartbeat_for(0.5)  # the rate is read over the flood and a little after
    tels = host.telemetry_since(mark)
    # No reboot (the board clock and the TEL seq run on), the pressure held, the rate kept.
    assert all(p.seq_distance(b.seq, a.seq) == 1 for a, b in itertools.pairwise(tels))
    bad = [t for t in tels if not (t.status == INFLATING | ARMED and t.faults == 0)]
    bad += [t for t in tels if abs(t.inflation_kpa - HELD_KPA) >= 5.0]
    assert not bad, bad
    # The firmware's clock is emulated: its rate is exact whatever the machine does. The simulated
    # board runs on the wall clock: a loaded machine that wakes its thread late costs it periods
    # (PROTOCOL.md section 9), so it is held only to keep streaming.
    assert rate_hz(tels) >= (90.0 if board.name == "firmware" else 50.0)
    # And the host falls silent after it: the watchdog still vents.
    tripped = host.wait_telemetry(lambda t: t.faults & p.Fault.WATCHDOG, 2.0, "WATCHDOG latched")
    assert tripped.status == VENTED


def field_edge_requests() -> list[tuple[str, tuple[str, ...]]]:
    """Every request kind with every field edge, and every LIM field past its bound: under a
    LIM of 100 kPa, so no INF the board takes inflates the rig far."""
    base = ["100", "1000", "120", QUIET_WATCHDOG_MS]
    requests: list[tuple[str, tuple[str, ...]]] = [("LIM", tuple(base))]
    requests += [(kind, (text,)) for kind in ("INF", "VAC", "RATE") for text in FIELD_EDGES]
    requests += [("RATE", ("100",)), ("INF", ("50",))]
    edges = ("0", "-1", "301", "5001", "121", "49", "10001", "abc", "1e39", "40", "60")

    def lim_edges(position: int) -> list[tuple[str, tuple[str, ...]]]:
        return [("LIM", tuple(text if i == position else f for i, f in enumerate(base)))
                for text in edges]  # fmt: skip

    requests += [r for position in range(3) for r in lim_edges(position)]
    requests += [("ID", ()), ("CLR", ()), ("HB", ("1",)), ("VENT", ("x",)), ("NOPE", ())]
    # The watchdog's edges come last: once one of 60..301 ms is taken, a loaded machine's pause
    # between two requests may trip it (CLR then answers 02, a latched WATCHDOG). Only LIM and
    # VENT follow, and neither answer depends on a fault.
    return [*requests, *lim_edges(3), ("VENT", ())]


def test_every_field_edge_and_refusal_is_answered_word_for_word_as_the_simulated_board(
    host: WireHost,
) -> None:
    # The firmware's answers over the wire, from the ELF that is flashed (not the host build):
    # the same fields, the same digits, the same error texts as the simulated board's.
    reference = SimBoard(SimWorld(GripperParams(), load_scene("empty")))
    for kind, fields in field_edge_requests():
        reference.receive(p.encode(p.Frame(1, kind, fields)), 0.0)
        (expected,) = [f for f in p.FrameDecoder().feed(reference.tick(0.0)) if f.kind != "TEL"]
        got = host.request(kind, *fields)
        if kind == "ID":  # the model names the board
            expected = p.Frame(1, "OK", expected.fields[:1] + expected.fields[2:])
            got = p.Frame(got.seq, got.kind, got.fields[:1] + got.fields[2:])
        assert (got.kind, got.fields) == (expected.kind, expected.fields), (kind, fields)


def test_a_host_that_stops_reading_loses_whole_frames_never_part_of_one(host: WireHost) -> None:
    # At RATE 2000 the board fills the pty in well under 3 s; what it cannot send is lost, as on
    # a UART, but the host must see no frame cut in two when it reads again.
    ok(host, "RATE", "2000")
    host.request("HB")
    rejected, skipped = host.decoder.stats.rejected, host.decoder.stats.bytes_skipped
    host.stop_reading(3.0)
    mark = host.mark()
    host.heartbeat_for(0.5)
    assert (host.decoder.stats.rejected, host.decoder.stats.bytes_skipped) == (rejected, skipped)
    assert len(host.telemetry_since(mark)) > 100
    assert ok(host, "RATE", "100") == ("RATE", "100")
