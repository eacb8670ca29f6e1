"""CauseLog: a cause is logged when it starts, changes or clears, reminded rarely, else counted."""

from __future__ import annotations

from octogripper_ros.reporting import CauseLog, LogLine


def test_a_repeated_cause_is_logged_once_then_reminded_at_the_reminder_period() -> None:
    log = CauseLog(reminder_s=60.0)
    lines = []
    for i in range(7200):  # a missing port retried twice a second for an hour
        line = log.report("link /dev/ttyUSB0", "port does not exist", now=i * 0.5)
        if line is not None:
            lines.append(line)
    assert lines[0] == LogLine("error", "port does not exist")
    assert 59 <= len(lines) <= 61  # one reminder a minute, not 7200 lines
    assert "still: port does not exist (120 more in the last 60 s" in lines[1].text
    assert log.count("link /dev/ttyUSB0") == 7200
    assert log.totals["link /dev/ttyUSB0"] == 7200


def test_a_changed_cause_is_logged_at_once_naming_the_one_before() -> None:
    log = CauseLog(reminder_s=60.0)
    assert log.report("k", "does not exist", 0.0) is not None
    assert log.report("k", "does not exist", 0.5) is None
    line = log.report("k", "permission denied", 1.0)
    assert line == LogLine("error", "permission denied (before: does not exist)")
    assert log.active("k") == "permission denied" and log.count("k") == 1


def test_clearing_is_said_once_with_how_long_and_how_often() -> None:
    log = CauseLog(reminder_s=60.0)
    for i in range(3):
        log.report("k", "no answer", float(i), level="warn")
    line = log.clear("k", 10.0, "connected to octoboard")
    assert line is not None and line.level == "info"
    assert line.text == "connected to octoboard; cleared after 10.0 s (3 times): no answer"
    assert log.clear("k", 11.0) is None  # nothing to clear twice
    assert log.active("k") == "" and log.count("k") == 0
    assert log.report("k", "no answer", 12.0) is not None  # a new episode is news again


def test_keys_are_independent() -> None:
    log = CauseLog(reminder_s=60.0)
    assert log.report("a", "x", 0.0) is not None
    assert log.report("b", "x", 0.0) is not None
    assert log.clear("a", 1.0) is not None
    assert log.report("b", "x", 2.0) is None


def test_a_new_detail_of_the_same_cause_is_counted_and_shown_in_the_reminder() -> None:
    log = CauseLog(reminder_s=1.0)
    first = log.report("setpoint", "EnvelopeError", 0.0, "warn", "270000.0 Pa refused")
    assert first == LogLine("warn", "270000.0 Pa refused")
    assert log.report("setpoint", "EnvelopeError", 0.5, "warn", "280000.0 Pa refused") is None
    reminder = log.report("setpoint", "EnvelopeError", 1.0, "warn", "290000.0 Pa refused")
    assert reminder is not None and reminder.text.startswith("still: 290000.0 Pa refused")
    changed = log.report("setpoint", "LinkError", 1.1, "warn", "not connected")
    assert changed == LogLine("warn", "not connected (before: 290000.0 Pa refused)")
