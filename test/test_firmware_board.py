"""What only the reference firmware does, on the emulated ATmega2560 and its rig: the hardware
behind the protocol (a cut sensor wire, stuck valves, the reset into the safe state, a full
line) and the proportional-valve build."""

from __future__ import annotations

import statistics
from collections.abc import Iterator

import pytest
from board_rig import FirmwareUnderTest, WireHost, fresh_start, wired

from octogripper_ros.link import wire as p

VENTED, ARMED = p.Status.VENTED, p.Status.WATCHDOG_ARMED
OVERPRESSURE, SENSOR = p.Fault.OVERPRESSURE, p.Fault.SENSOR


@pytest.fixture(scope="module")
def rig() -> Iterator[tuple[FirmwareUnderTest, WireHost]]:
    with wired(FirmwareUnderTest()) as rig:
        yield rig


@pytest.fixture
def firmware(
    rig: tuple[FirmwareUnderTest, WireHost],
) -> Iterator[tuple[FirmwareUnderTest, WireHost]]:
    board, host = rig
    fresh_start(board, host)
    yield board, host
    for command in (
        "sensor inflation ok",
        "sensor vacuum ok",
        "fill-stuck off",
        "exhaust-blocked off",
    ):
        board.rig(command)


def ok(host: WireHost, kind: str, *fields: str) -> tuple[str, ...]:
    answer = host.request(kind, *fields)
    assert answer.kind == "OK", f"{kind} {fields}: {answer}"
    return answer.fields


def test_a_reset_vents_both_lines_with_no_host(
    firmware: tuple[FirmwareUnderTest, WireHost],
) -> None:
    board, host = firmware
    ok(host, "INF", "200.0")
    ok(host, "VAC", "-80.0")
    host.heartbeat_for(0.8)
    tel = host.latest_telemetry()
    assert tel.inflation_kpa > 190.0 and tel.vacuum_kpa < -50.0
    board.reboot()  # nothing is sent from here on: the de-energised valves vent by themselves
    host.wait_telemetry(
        lambda t: t.board_time_ms < 300 and t.inflation_kpa < 5.0 and t.vacuum_kpa > -5.0,
        3.0,
        "both lines vented within 0.3 s of the reset",
    )


@pytest.mark.parametrize("line", ["inflation", "vacuum"])
def test_a_cut_sensor_wire_latches_sensor_and_vents(
    firmware: tuple[FirmwareUnderTest, WireHost], line: str
) -> None:
    board, host = firmware
    ok(host, "INF", "100.0")
    ok(host, "VAC", "-80.0")
    host.heartbeat_for(0.5)
    board.rig(f"sensor {line} open")
    tel = host.wait_telemetry(lambda t: t.faults & SENSOR, 1.0, "SENSOR latched")
    assert tel.status == VENTED | ARMED
    assert host.request("INF", "50.0").fields[0] == "FAULT"
    host.send("CLR")
    host.heartbeat_for(0.1)
    assert host.latest_telemetry().faults & SENSOR  # the cause is still there: latched again
    board.rig(f"sensor {line} ok")
    host.heartbeat_for(0.1)
    assert ok(host, "CLR") == ("CLR", "04")
    host.wait_telemetry(lambda t: t.faults == 0, 1.0, "cleared once the wire is back")


def test_stuck_valves_are_caught_by_overpressure(
    firmware: tuple[FirmwareUnderTest, WireHost],
) -> None:
    board, host = firmware
    ok(host, "INF", "250.0")
    host.heartbeat_for(0.6)
    board.rig("fill-stuck on")
    board.rig("exhaust-blocked on")  # nothing the board does can stop the rise
    host.send("HB")
    tel = host.wait_telemetry(lambda t: t.faults & OVERPRESSURE, 2.0, "OVERPRESSURE latched")
    assert 305.0 < tel.inflation_kpa < 330.0 and tel.status == VENTED | ARMED
    board.rig("fill-stuck off")
    board.rig("exhaust-blocked off")
    # it had commanded the vent all along: the line falls as soon as the valves are free
    host.heartbeat_until(lambda t: t.inflation_kpa < 5.0, 3.0, "vented once the valves are free")
    # (The rise may have run past the sensor's range before the valves were freed: SENSOR.)
    assert int(ok(host, "CLR")[1], 16) & OVERPRESSURE


def test_at_2000_hz_the_line_is_full_and_answers_still_get_through(
    firmware: tuple[FirmwareUnderTest, WireHost],
) -> None:
    _, host = firmware
    ok(host, "RATE", "2000")
    mark = host.mark()
    host.heartbeat_for(0.6, period=0.05)
    frames = host.since(mark)
    tels = [p.Telemetry.from_frame(r.frame) for r in frames if r.frame.kind == "TEL"]
    answers = [r for r in frames if r.frame.kind == "OK"]
    assert len(answers) >= 10  # every heartbeat answered
    # Counted in the board's own (emulated) time and by its TEL seq (frames it sent, whether or
    # not the host read them all): a loaded machine slows the emulation and the host, never the
    # line. The host's heartbeats share the line (more of them while the emulation lags), so
    # the line is full when TEL and answers together fill it, not TEL alone.
    first, last = tels[0], tels[-1]
    seconds = (last.board_time_ms - first.board_time_ms) / 1000.0
    tel_sent = p.seq_distance(last.seq, first.seq)
    tel_bytes = sum(len(p.encode(r.frame)) for r in frames if r.frame.kind == "TEL") / len(tels)
    answer_bytes = sum(len(p.encode(r.frame)) for r in answers)
    per_s = tel_sent / seconds
    # simavr's UART moves a byte in 11 bit times at 117647 baud: 10695 bytes/s, ~300 frames/s
    # of these. Margin: 1 ms of board time, and the frames at the window's two ends, are ~2 %.
    line = (tel_sent * tel_bytes + answer_bytes) / seconds / 10695.0
    assert 0.95 <= line <= 1.05, f"{line:.3f} of the line's bytes/s ({per_s:.0f} TEL/s)"
    assert per_s <= 340.0  # not 2000/s: the board sends what the line takes
    ok(host, "RATE", "100")


def settled(host: WireHost, setpoint: str, seconds: float = 0.5) -> list[float]:
    """Inflation readings over the last 0.2 s of `seconds` at the setpoint."""
    ok(host, "INF", setpoint)
    host.heartbeat_for(seconds - 0.2)
    mark = host.mark()
    host.heartbeat_for(0.2)
    return [t.inflation_kpa for t in host.telemetry_since(mark)]


def test_on_off_valves_hold_high_pressure_finely_and_low_within_half_a_step(
    firmware: tuple[FirmwareUnderTest, WireHost],
) -> None:
    _, host = firmware
    assert all(abs(v - 250.0) < 2.0 for v in settled(host, "250.0", 0.8))
    assert all(abs(v - 120.0) < 3.0 for v in settled(host, "120.0"))
    # Near 0 kPa one cycle of the supply moves 10-16 kPa: half a step is the resolution.
    assert all(abs(v - 30.0) < 8.0 for v in settled(host, "30.0"))


def test_the_proportional_valve_build_holds_any_pressure() -> None:
    board = FirmwareUnderTest(output="proportional")
    host = WireHost(board.link_path)
    try:
        host.wait_telemetry(lambda t: t.status == VENTED, 5.0, "the proportional build streaming")
        assert all(abs(v - 250.0) < 2.0 for v in settled(host, "250.0", 0.8))
        # Held on average to a fraction of a kPa; one reading is the sensor's noise on top (0.3
        # kPa sigma, 0.6 kPa ADC steps: 28.1 is seen, 3 steps off, about 1 reading in 80). The
        # mean of 100 readings sits 0.2 kPa low (29.78-29.83 in 5 runs); 20 readings (0.2 s)
        # scatter 0.1 kPa more, and a loaded run once saw 29.5 against this bound.
        ok(host, "INF", "30.0")
        host.heartbeat_for(0.6)  # 250 -> 30 kPa is over by 0.5 s
        mark = host.mark()
        host.heartbeat_for(1.0)
        readings = [t.inflation_kpa for t in host.telemetry_since(mark)]
        assert len(readings) >= 50, readings
        assert abs(statistics.fmean(readings) - 30.0) < 0.5, readings
        assert all(abs(v - 30.0) < 2.5 for v in readings), readings
        ok(host, "VENT")
        host.heartbeat_for(0.3)
        assert host.latest_telemetry().inflation_kpa < 3.0  # 0 V on its input: full exhaust
    finally:
        host.close()
        board.stop()


def test_the_port_can_be_closed_and_opened_again() -> None:
    board = FirmwareUnderTest()
    try:
        for _ in range(3):  # what the driver does on every reconnect
            host = WireHost(board.link_path)
            try:
                host.wait_telemetry(lambda _t: True, 5.0, "the board streaming")
                assert ok(host, "ID")[1].startswith("octoboard")
            finally:
                host.close()
    finally:
        board.stop()
