"""The board decides contact (docs/PROTOCOL.md section 15), through the real serial path, for
both boards: the simulated board and the reference firmware on an emulated ATmega2560, each on
the sheet scene (the suckers reach the sheet 2 s after the vacuum comes on). The decisions come
in CON frames stamped with board time, TEL's SEALED bit follows them, and a vent ends both."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from board_rig import BoardUnderTest, FirmwareUnderTest, SimUnderTest, WireHost, fresh_start, wired

from octogripper_ros.link import ContactReport
from octogripper_ros.link import wire as p

SEALED, VACUUM_ON = p.Status.SEALED, p.Status.VACUUM_ON
TOUCH_MS = 2000  # config/scenes/sheet.yaml: contact_delay_s


@pytest.fixture(scope="module", params=["sim", "firmware"])
def rig(request: pytest.FixtureRequest) -> Iterator[tuple[BoardUnderTest, WireHost]]:
    scene = "sheet"
    board = SimUnderTest(scene) if request.param == "sim" else FirmwareUnderTest(scene=scene)
    with wired(board) as rig:
        yield rig


def ok(host: WireHost, kind: str, *fields: str) -> tuple[str, ...]:
    answer = host.request(kind, *fields)
    assert answer.kind == "OK", f"{kind} {fields}: {answer}"
    return answer.fields


def reports(host: WireHost, mark: int) -> list[ContactReport]:
    return [ContactReport.from_frame(r.frame) for r in host.since(mark) if r.frame.kind == "CON"]


def test_the_board_decides_the_seal_stamps_it_and_sets_the_bit(
    rig: tuple[BoardUnderTest, WireHost],
) -> None:
    board, host = rig
    fresh_start(board, host)
    assert ok(host, "ID")[-1] == "CON"  # the feature, in the sixth field
    ok(host, "LIM", "250", "2000", "120", "2000")  # a starved test process trips no watchdog
    mark = host.mark()
    ok(host, "VAC", "-80.0")
    on = host.wait_telemetry(lambda t: t.status & VACUUM_ON, 5.0, "the vacuum on", mark)
    first_sealed = host.heartbeat_until(lambda t: t.status & SEALED, 20.0, "TEL's SEALED bit")
    ready, sealed = reports(host, mark)
    assert (ready.seq, ready.decision, ready.rule) == (0, "READY", "SETTLED")
    assert ready.baseline_kpa is not None and -66.0 < ready.baseline_kpa < -45.0
    assert (sealed.seq, sealed.decision, sealed.rule) == (1, "SEALED", "DROP")
    assert sealed.baseline_kpa is not None and sealed.delta_kpa <= -2.5
    # Decided within a few ms of the touch, by the board's own clock (TEL's: `on` is at most a
    # telemetry period after the vacuum came on), onset before it.
    assert TOUCH_MS - 10 <= sealed.board_time_ms - on.board_time_ms <= TOUCH_MS + 60
    assert 0 <= sealed.board_time_ms - sealed.onset_ms <= 30
    # The decision is on the wire no later than the first TEL that says so, and no TEL says so
    # before the decision's ms.
    frames = host.since(mark)
    con_at = next(i for i, r in enumerate(frames) if r.frame.kind == "CON" and r.frame.seq == 1)
    tel_at = next(
        i for i, r in enumerate(frames)
        if r.frame.kind == "TEL" and p.Telemetry.from_frame(r.frame).status & SEALED
    )  # fmt: skip
    assert con_at < tel_at and first_sealed.board_time_ms >= sealed.board_time_ms
    # A vent stops the detector: the bit goes, and no decision follows (a vent is no lost).
    vent = host.mark()
    ok(host, "VAC", "0.0")
    host.heartbeat_until(lambda t: not t.status & (SEALED | VACUUM_ON), 5.0, "the bit cleared")
    host.heartbeat_for(0.5)
    assert reports(host, vent) == []
