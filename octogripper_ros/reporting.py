"""Quiet, honest logs: a cause is told once when it starts, changes or clears (no ROS).

A missing port retried twice a second, or a publisher flooding bad setpoints, must not write
thousands of identical lines. `CauseLog` says a cause when it starts, again when it changes or
clears, and reminds at most every `reminder_s` while it lasts; everything in between is only
counted (the node puts the counts on /diagnostics).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass


@dataclass(frozen=True)
class LogLine:
    """One line to log: `level` is 'info', 'warn' or 'error'."""

    level: str
    text: str


@dataclass
class _Cause:
    cause: str
    text: str  # the latest detail
    level: str
    since: float
    count: int = 1
    reminded: float = 0.0
    repeats_since_reminder: int = 0


class CauseLog:
    """Thread-safe: the I/O threads and the executor report into one log."""

    def __init__(self, reminder_s: float = 60.0) -> None:
        self.reminder_s = reminder_s
        self._lock = threading.Lock()
        self._active: dict[str, _Cause] = {}
        self.totals: dict[str, int] = {}  # occurrences per key, ever

    def report(
        self, key: str, cause: str, now: float, level: str = "error", detail: str = ""
    ) -> LogLine | None:
        """`cause` happened (again) for `key`; return the line to log now, if any.

        `detail` is what to say (default: the cause itself); a new detail with the same cause
        (another out-of-range value) is not a new cause, so it is not logged at once.
        """
        text = detail or cause
        with self._lock:
            self.totals[key] = self.totals.get(key, 0) + 1
            current = self._active.get(key)
            if current is None or current.cause != cause:
                self._active[key] = _Cause(cause, text, level, since=now, reminded=now)
                if current is None:
                    return LogLine(level, text)
                return LogLine(level, f"{text} (before: {current.text})")
            current.text = text
            current.count += 1
            current.repeats_since_reminder += 1
            if now - current.reminded < self.reminder_s:
                return None
            repeats = current.repeats_since_reminder
            current.reminded, current.repeats_since_reminder = now, 0
            return LogLine(
                level,
                f"still: {text} ({repeats} more in the last {self.reminder_s:g} s, "
                f"{current.count} since {now - current.since:.0f} s ago)",
            )

    def clear(self, key: str, now: float, text: str = "") -> LogLine | None:
        """`key`'s cause is gone; say so once (with `text`, e.g. 'connected to ...')."""
        with self._lock:
            current = self._active.pop(key, None)
        if current is None:
            return None
        times = f"{current.count} time{'s' if current.count != 1 else ''}"
        what = f"{text}; " if text else ""
        return LogLine(
            "info",
            f"{what}cleared after {now - current.since:.1f} s ({times}): {current.text}",
        )

    def active(self, key: str) -> str:
        """The cause `key` has now ('' if none)."""
        with self._lock:
            current = self._active.get(key)
        return current.text if current is not None else ""

    def count(self, key: str) -> int:
        """Occurrences of the present cause of `key` (0 if none)."""
        with self._lock:
            current = self._active.get(key)
        return current.count if current is not None else 0
