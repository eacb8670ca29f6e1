"""DriverWatch: the driver's 1 Hz state and its pressure stream become one cause, told once,
and one event for the task machine per change (issue 17 item 8: a quiet task node)."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis_profiles import examples

from octogripper_ros.driver_report import NOT_CONFIGURED, DriverReport, HardwareState
from octogripper_ros.link import LinkState
from octogripper_ros.link import wire as p
from octogripper_ros.task.driver_watch import Cause, DriverWatch, Report
from octogripper_ros.task.events import DriverFault, LinkLost, LinkRestored

CONNECTED = HardwareState(LinkState.CONNECTED, "connected to sim", p.Fault(0), 0, "", 0)
OK = DriverReport(CONNECTED, active=True)
UNCONFIGURED = DriverReport(NOT_CONFIGURED, active=False)
INACTIVE = replace(OK, active=False)
FAULTED = replace(OK, state=replace(CONNECTED, faults=p.Fault.WATCHDOG))


NO_FAULTS = p.Fault(0)


def pulled(attempt: int, faults: p.Fault = NO_FAULTS) -> DriverReport:
    """The driver retrying a pulled cable: its state and words change at every retry."""
    link = LinkState.CONNECTING if attempt % 2 else LinkState.DISCONNECTED
    words = f"port /dev/x missing (retry {attempt})"
    return replace(OK, state=replace(CONNECTED, link=link, link_message=words, faults=faults))


class Run:
    """A watch fed like the node feeds it: driver_state at 1 Hz, samples and ticks at 50 Hz."""

    def __init__(self, rate_hz: int = 50) -> None:
        self.rate_hz = rate_hz
        self.t = 0.0
        self.watch = DriverWatch(link_timeout_s=1.0)
        self.events: list[object] = []
        self.lines: list[str] = []
        self.changes = 0  # of the watch's cause

    def take(self, report: Report) -> None:
        self.events += report.events
        self.lines += [line.text for line in report.lines]
        self.changes += bool(report.events) or any("cleared" in x.text for x in report.lines)

    def seconds(self, n: int, state: DriverReport | None, samples: bool) -> None:
        for i in range(n * self.rate_hz):
            self.t = round(self.t + 1.0 / self.rate_hz, 9)
            if samples:
                self.take(self.watch.on_sample(self.t))
            self.take(self.watch.tick(self.t))
            if state is not None and i % self.rate_hz == 0:
                self.take(self.watch.on_state(state, self.t))

    def clear(self) -> None:
        self.events.clear()
        self.lines.clear()


def test_an_unconfigured_driver_is_told_once_and_reminded_once_a_minute() -> None:
    r = Run()
    r.seconds(20, UNCONFIGURED, samples=False)
    assert r.lines == ["driver reports the link disconnected: driver is not configured"]
    assert r.events == [LinkLost(r.lines[0])]  # the machine hears it once too
    assert r.watch.why_not_ready(r.t) == r.lines[0]
    r.seconds(45, UNCONFIGURED, samples=False)
    assert len(r.lines) == 2 and r.lines[1].startswith("still: driver reports the link")
    assert len(r.events) == 1


def test_a_pulled_cable_is_one_cause_however_the_retries_word_it() -> None:
    r = Run()
    r.seconds(2, OK, samples=True)
    assert r.lines == [] and r.events == [] and r.watch.why_not_ready(r.t) == ""
    for attempt in range(20):
        r.seconds(1, pulled(attempt), samples=False)
    assert len(r.lines) == 1 and "port /dev/x missing" in r.lines[0]
    assert [type(e) for e in r.events] == [LinkLost]
    assert "missing (retry 19)" in r.watch.why_not_ready(r.t)  # its latest words
    r.clear()
    r.seconds(2, OK, samples=True)
    assert r.events == [LinkRestored()]
    assert len(r.lines) == 1 and r.lines[0].startswith("driver ready; cleared after 2")


def test_an_inactive_driver_is_said_to_be_inactive_not_a_link_down() -> None:
    r = Run()
    r.seconds(2, OK, samples=True)
    r.seconds(10, INACTIVE, samples=False)  # deactivated: it stops publishing too
    why = r.watch.why_not_ready(r.t)
    assert why.startswith("driver is connected but not active") and "link" not in why
    assert r.lines == [why] and r.events == [LinkLost(why)]
    r.clear()
    # Activated: ready at once, before its first sample (nothing about a quiet stream).
    r.take(r.watch.on_state(OK, r.t))
    assert r.events == [LinkRestored()] and r.watch.why_not_ready(r.t) == ""
    r.seconds(3, OK, samples=True)
    assert r.events == [LinkRestored()] and len(r.lines) == 1 and "cleared" in r.lines[0]


def test_faults_latched_fail_the_machine_once_and_refuse_attempts() -> None:
    r = Run()
    r.seconds(2, OK, samples=True)
    r.seconds(5, FAULTED, samples=True)
    assert [type(e) for e in r.events] == [DriverFault]
    assert "WATCHDOG" in r.watch.why_not_ready(r.t) and r.watch.cause is Cause.FAULTS
    r.clear()
    r.seconds(2, OK, samples=True)
    assert r.events == [] and len(r.lines) == 1  # no link was lost: nothing to restore
    assert r.watch.last_problem.startswith("driver reports board faults: WATCHDOG")


def test_a_quiet_stream_is_a_lost_link_and_comes_back_with_a_sample() -> None:
    r = Run()
    r.seconds(2, None, samples=True)  # a driver that publishes no driver_state at all
    r.seconds(5, None, samples=False)
    assert [type(e) for e in r.events] == [LinkLost] and len(r.lines) == 1
    assert "no pressure readings from the driver for 1.0" in r.lines[0]
    assert "for 5." in r.watch.why_not_ready(r.t)  # how long now, not when it was first told
    r.clear()
    r.seconds(1, None, samples=True)
    assert r.events == [LinkRestored()] and r.watch.why_not_ready(r.t) == ""


def test_start_up_says_no_readings_yet_and_a_ready_driver_that_sends_none_is_told() -> None:
    r = Run()
    r.seconds(5, None, samples=False)  # a slow start, or no driver yet: not a stream gone quiet
    assert r.events == [] and r.lines == []
    assert r.watch.why_not_ready(r.t) == "no pressure readings from the driver yet"
    r.seconds(5, OK, samples=False)  # says it is active, yet nothing arrives (a remap gone wrong)
    assert [type(e) for e in r.events] == [LinkLost] and len(r.lines) == 1
    assert r.lines[0] == "no pressure readings from the driver since it reported itself ready"


def test_the_link_outranks_faults_and_faults_remain_when_it_comes_back() -> None:
    r = Run()
    r.seconds(2, OK, samples=True)
    r.seconds(2, pulled(0, p.Fault.WATCHDOG), samples=False)
    assert [type(e) for e in r.events] == [LinkLost]
    r.seconds(2, FAULTED, samples=True)
    assert [type(e) for e in r.events] == [LinkLost, LinkRestored, DriverFault]
    assert len(r.lines) == 2 and "(before: driver reports the link" in r.lines[1]


STATES = st.sampled_from([OK, UNCONFIGURED, INACTIVE, FAULTED, pulled(0), pulled(1), None])


@settings(max_examples=examples(200), deadline=None)
@given(
    script=st.lists(st.tuples(STATES, st.booleans(), st.sampled_from([1, 2, 5, 70])), max_size=8)
)
def test_lines_and_events_come_only_with_a_change_of_cause(script) -> None:
    """Whatever the driver does, for however long: a line per change of cause (plus one
    reminder a minute), and the machine's events pair up (no restore without a loss)."""
    r = Run(rate_hz=10)
    total = 0
    for state, samples, seconds in script:
        r.seconds(seconds, state, samples)
        total += seconds
    assert len(r.lines) <= r.changes + total // 60 + 1
    lost = False
    for event in r.events:
        if isinstance(event, LinkRestored):
            assert lost
        lost = isinstance(event, LinkLost) or (lost and isinstance(event, DriverFault))
    assert (r.watch.cause is Cause.NONE) == (r.watch.text == "")
