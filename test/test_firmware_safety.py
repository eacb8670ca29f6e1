"""The firmware's safety rules at their exact boundaries, on the host build of its board logic
(millisecond by millisecond, no emulator): watchdog, overpressure, sensor range, dwell, ramp,
the telemetry schedule (docs/PROTOCOL.md section 9)."""

from __future__ import annotations

from firmware_core import CBoard, library

from octogripper_ros.link import wire as p

LIB = library()
WATCHDOG, OVERPRESSURE, DWELL = p.Fault.WATCHDOG, p.Fault.OVERPRESSURE, p.Fault.DWELL


def test_the_watchdog_trips_one_millisecond_after_its_timeout() -> None:
    board = CBoard(LIB)
    board.control(0)
    assert board.request(1, "LIM", "250", "1000", "120", "200", now_ms=1000).kind == "OK"
    assert board.request(2, "INF", "100.0", now_ms=1000).kind == "OK"
    board.control(1200)  # 200 ms of silence: not yet "longer than the timeout"
    assert board.target_kpa > 0.0 and board.faults == 0
    board.control(1201)
    assert board.target_kpa == 0.0 and board.faults == WATCHDOG
    assert board.status == p.Status.VENTED  # and disarmed


def test_a_frame_answered_with_err_still_feeds_the_watchdog() -> None:
    board = CBoard(LIB)
    board.control(0)
    board.request(1, "INF", "50.0", now_ms=0)
    assert board.request(2, "NOPE", now_ms=400).kind == "ERR"
    board.control(800)  # 400 ms after the ERR-answered frame, 800 after the last OK
    assert board.faults == 0


def test_overpressure_trips_above_310_kpa_whatever_lim_says() -> None:
    board = CBoard(LIB)
    board.control(0)
    board.request(1, "INF", "250.0")
    board.control(1, inflation_kpa=310.0)
    assert board.faults == 0
    board.control(2, inflation_kpa=310.1)
    assert board.faults == OVERPRESSURE and board.target_kpa == 0.0


def test_dwell_trips_after_max_dwell_above_the_threshold_and_keeps_its_timer() -> None:
    board = CBoard(LIB)
    board.control(0)
    board.request(1, "LIM", "250", "1000", "0.5", "10000")
    board.request(2, "INF", "100.0")
    board.control(1000, inflation_kpa=20.0)  # at the threshold: not dwelling
    board.control(1001, inflation_kpa=20.1)  # dwelling from here
    board.request(3, "LIM", "250", "1000", "0.5", "10000", now_ms=1200)  # cannot restart it
    board.control(1501, inflation_kpa=90.0)
    assert board.faults == 0
    board.control(1502, inflation_kpa=90.0)
    assert board.faults == DWELL and board.target_kpa == 0.0


def test_a_sensor_out_of_range_vents_and_latches_sensor() -> None:
    board = CBoard(LIB)
    board.control(0)
    board.request(1, "INF", "100.0")
    board.control(1)
    assert board.target_kpa > 0.0
    board.sensor_fault()
    board.control(2)
    assert board.faults == p.Fault.SENSOR and board.target_kpa == 0.0


def test_the_ramp_rises_at_its_rate_and_falls_at_once() -> None:
    board = CBoard(LIB)
    board.control(0)
    board.request(1, "LIM", "250", "1000", "120", "10000")
    board.request(2, "INF", "100.0")
    for ms in range(1, 11):
        board.control(ms)
    assert abs(board.target_kpa - 10.0) < 1e-3  # 1 kPa per ms
    board.control(30)  # a late cycle: 20 ms at once
    assert abs(board.target_kpa - 30.0) < 1e-3
    board.request(3, "INF", "5.0")
    board.control(31)
    assert board.target_kpa == 5.0


def test_telemetry_keeps_its_average_and_catches_up_one_period_at_most() -> None:
    board = CBoard(LIB)
    board.request(1, "RATE", "50", now_ms=0)
    sent = [t.board_time_ms for ms in range(0, 200) for t in board.telemetry(ms)]
    assert sent == list(range(0, 200, 20))
    # A loop that stalled 200 ms owes ten frames. Next due = max(due + period, now - period):
    # the overdue frame and one missed period go out, then the 20 ms grid resumes.
    assert len(board.telemetry(400)) == 3
    assert [t.board_time_ms for ms in range(401, 460) for t in board.telemetry(ms)] == [420, 440]
