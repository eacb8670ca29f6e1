"""What the task node knows of its driver, from the driver's state topic and its pressure
stream: one cause at a time, each told once (no ROS).

    watch = DriverWatch(link_timeout_s)
    report = watch.on_state(driver, now)   # every driver_state message (on change and at 1 Hz)
    report = watch.on_sample(now)          # every pressure sample
    report = watch.tick(now)               # the node's timer: a stream gone quiet
    watch.why_not_ready(now)               # '' or why an attempt cannot start now

`driver` is the DriverReport a driver_state message says (nodes/driver_state.py reads it).
A `Report` carries the task machine's events for a change of cause (`LinkLost` when the driver
cannot carry out commands, `DriverFault` for board faults latched, `LinkRestored` when that is
over) and the log lines a CauseLog lets through: a cause is told when it starts, changes or
clears, and reminded once a minute while it lasts, so the driver's 1 Hz state never becomes a
line a second. The causes, worst first:

  link      the driver reports its link down (or itself unconfigured: its link is then
            'disconnected: driver is not configured')
  inactive  connected, but the driver is not active: it neither commands nor publishes
  faults    board faults latched (the driver's clear_faults clears them)
  quiet     no pressure for link_timeout_s while the driver says all is well (counted from
            its last sample, or from when it reported itself ready: a task node that has
            heard nothing at all yet only answers "no pressure readings from the driver yet")
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from octogripper_ros.driver_report import DriverReport
from octogripper_ros.link import LinkState
from octogripper_ros.link import wire as p
from octogripper_ros.reporting import CauseLog, LogLine
from octogripper_ros.task.events import DriverFault, LinkLost, LinkRestored

WatchEvent = LinkLost | DriverFault | LinkRestored


class Cause(StrEnum):
    NONE = ""
    LINK = "link"
    INACTIVE = "inactive"
    FAULTS = "faults"
    QUIET = "quiet"


# Causes under which the driver cannot carry out the task's commands at all.
_LOST = frozenset({Cause.LINK, Cause.INACTIVE, Cause.QUIET})
_KEY = "driver"  # the CauseLog key: one cause at a time


@dataclass(frozen=True)
class Report:
    events: list[WatchEvent] = field(default_factory=list)
    lines: list[LogLine] = field(default_factory=list)


class DriverWatch:
    def __init__(self, link_timeout_s: float, causes: CauseLog | None = None) -> None:
        self.link_timeout_s = link_timeout_s
        self.causes = causes or CauseLog()
        self._driver: DriverReport | None = None  # the driver's last word (None: not heard)
        self._last_sample: float | None = None
        # Pressure is expected from this moment on: the driver reported itself ready (one just
        # activated has not published yet). Not from start-up: a slow start is no quiet stream.
        self._expect_from: float | None = None
        self._cause = Cause.NONE
        self._text = ""
        self.last_problem = ""  # the words of the last cause, kept after it clears

    @property
    def cause(self) -> Cause:
        return self._cause

    @property
    def text(self) -> str:
        """The present cause in words ('' when the driver is ready)."""
        return self._text

    # -- inputs ---------------------------------------------------------------------------
    def on_state(self, driver: DriverReport, now: float) -> Report:
        was_ready = self._driver is not None and self._reported_cause() is Cause.NONE
        self._driver = driver
        if self._reported_cause() is Cause.NONE and not was_ready:
            self._expect_from = now
        return self._update(now, repeat=True)

    def on_sample(self, now: float) -> Report:
        self._last_sample = now
        return self._update(now)

    def tick(self, now: float) -> Report:
        return self._update(now)

    def why_not_ready(self, now: float) -> str:
        """Why an attempt cannot start now ('' if the driver can carry it out)."""
        if self._cause is not Cause.NONE:
            return self._text
        if self._last_sample is None:
            return "no pressure readings from the driver yet"
        return ""

    # -- the cause ------------------------------------------------------------------------
    def _reported_cause(self) -> Cause:
        driver = self._driver
        if driver is None:
            return Cause.NONE
        if driver.state.link is not LinkState.CONNECTED:
            return Cause.LINK
        if not driver.active:
            return Cause.INACTIVE
        if driver.state.faults:
            return Cause.FAULTS
        return Cause.NONE

    def _now_cause(self, now: float) -> tuple[Cause, str]:
        cause, driver = self._reported_cause(), self._driver
        if driver is not None and cause is Cause.LINK:
            state = driver.state
            return cause, f"driver reports the link {state.link.value}: {state.link_message}"
        if cause is Cause.INACTIVE:
            return cause, "driver is connected but not active (lifecycle: activate it)"
        if driver is not None and cause is Cause.FAULTS:
            faults = p.flag_names(driver.state.faults)
            return cause, f"driver reports board faults: {faults} (clear_faults clears them)"
        known = [t for t in (self._expect_from, self._last_sample) if t is not None]
        if known and now - max(known) > self.link_timeout_s:
            what = "no pressure readings from the driver"
            if self._last_sample is None:
                return Cause.QUIET, f"{what} since it reported itself ready"
            return Cause.QUIET, f"{what} for {now - max(known):.2f} s"
        return Cause.NONE, ""

    def _update(self, now: float, repeat: bool = False) -> Report:
        cause, text = self._now_cause(now)
        before, self._cause, self._text = self._cause, cause, text
        if cause is before:
            if cause is Cause.NONE or not repeat:
                return Report()
            # The driver's periodic state: counted, reminded once in a while, never a line each.
            line = self.causes.report(_KEY, cause.value, now, _level(cause), text)
            return Report(lines=[line] if line else [])
        events: list[WatchEvent] = []
        if before in _LOST and cause not in _LOST:
            events.append(LinkRestored())
        if cause in _LOST:
            events.append(LinkLost(text))
        elif cause is Cause.FAULTS:
            events.append(DriverFault(text))
        if cause is Cause.NONE:
            line = self.causes.clear(_KEY, now, "driver ready")
        else:
            self.last_problem = text
            line = self.causes.report(_KEY, cause.value, now, _level(cause), text)
        return Report(events, [line] if line else [])


def _level(cause: Cause) -> str:
    return "error" if cause is Cause.FAULTS else "warn"
