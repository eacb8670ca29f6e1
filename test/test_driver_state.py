"""driver_state's reader and writer: what the driver writes, the task node reads back the same;
a message that says no driver's state is refused whole, naming what is wrong."""

from __future__ import annotations

from dataclasses import replace

import pytest
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from hypothesis import given
from hypothesis import strategies as st

from octogripper_ros.driver_report import NOT_CONFIGURED, DriverReport, HardwareState
from octogripper_ros.link import LinkState
from octogripper_ros.link import wire as p
from octogripper_ros.nodes import driver_state
from octogripper_ros.nodes.driver_state import DriverStateError, read, write

CONNECTED = HardwareState(LinkState.CONNECTED, "connected to sim", p.Fault(0), 0, "", 0)
words = st.text(st.characters(codec="utf-8"), max_size=40)
reports = st.builds(
    DriverReport,
    st.builds(
        HardwareState,
        st.sampled_from(LinkState),
        words,
        st.integers(0, 0x1F).map(p.Fault),
        st.integers(0, 10**6),
        words,
        st.integers(0, 10**6),
    ),
    st.booleans(),
)


@given(reports)
def test_what_is_written_is_read_back_the_same(report: DriverReport) -> None:
    assert read(write(report, "sim")) == report


def test_the_wire_says_each_key_in_words() -> None:
    state = replace(CONNECTED, faults=p.Fault.WATCHDOG | p.Fault.DWELL, refused_setpoints=2)
    msg = write(DriverReport(state, active=True), "/dev/ttyACM0")
    assert {kv.key: kv.value for kv in msg.values} == {
        "link": "connected",
        "link_message": "connected to sim",
        "faults": "WATCHDOG+DWELL",
        "refused_setpoints": "2",
        "last_refusal": "",
        "dwell_trips": "0",
        "active": "true",
    }
    assert msg.level == DiagnosticStatus.ERROR and msg.message == "board faults: WATCHDOG+DWELL"
    assert msg.hardware_id == "/dev/ttyACM0" and msg.name == driver_state.NAME


def test_the_level_says_the_worst_first() -> None:
    ok = write(DriverReport(CONNECTED, active=False), "sim")
    assert (ok.level, ok.message) == (DiagnosticStatus.OK, "connected, no faults")
    down = write(DriverReport(NOT_CONFIGURED, active=False), "")
    assert down.level == DiagnosticStatus.ERROR
    assert down.message == "link disconnected: driver is not configured"


def with_value(key: str, value: str | None) -> DiagnosticStatus:
    msg = write(DriverReport(CONNECTED, active=True), "sim")
    values = [kv for kv in msg.values if kv.key != key]
    if value is not None:
        values.append(KeyValue(key=key, value=value))
    msg.values = values
    return msg


@pytest.mark.parametrize(
    ("key", "value", "why"),
    [
        ("link", None, "without link"),
        ("active", None, "without active"),
        ("link", "up", "'up' is not a valid LinkState"),
        ("faults", "WATCHDOG+FIRE", "no fault is called 'FIRE'"),
        ("faults", "", "no fault is called ''"),
        ("refused_setpoints", "-1", "'-1' is not a count"),
        ("dwell_trips", "two", "'two' is not a count"),
        ("active", "yes", "active is 'yes', not true/false"),
    ],
)
def test_a_message_that_says_no_state_is_refused_naming_why(
    key: str, value: str | None, why: str
) -> None:
    with pytest.raises(DriverStateError, match=why.replace("(", r"\(").replace("+", r"\+")):
        read(with_value(key, value))


def test_an_empty_message_names_every_missing_key() -> None:
    with pytest.raises(DriverStateError, match="without link, link_message, faults"):
        read(DiagnosticStatus())
