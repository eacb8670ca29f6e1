"""The driver's state topic: the contract between the driver and whoever acts on its faults.

`driver_state` (relative to the driver's namespace), `diagnostic_msgs/DiagnosticStatus`,
reliable, transient-local (a late subscriber gets the present state at once), published on
every change and once a second. `level` is OK, or ERROR while a link is not connected or a board
has a fault latched; `message` says why. Keys (all strings):

  link                connected | connecting | disconnected   (the worst of the driver's links)
  link_message        that link's own words (the cause when it is down)
  faults              latched board faults, e.g. WATCHDOG+DWELL, or none
  refused_setpoints   setpoints refused since configure (out of the envelope, fault latched)
  last_refusal        why the last one was refused
  dwell_trips         times the host's own dwell check vented the arm
  active              true while the driver commands and publishes (lifecycle 'active')

The name is the same whatever the driver's node is called: subscribers need its namespace only.
`write` and `read` are the one pair both sides use: a DriverReport (driver_report.py) in, the
same DriverReport out; a message that is not one is refused whole (DriverStateError).
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..driver_report import DriverReport, HardwareState
from ..link import LinkState
from ..link import wire as p

TOPIC = "driver_state"
QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
NAME = "octogripper driver"
KEYS = (
    "link",
    "link_message",
    "faults",
    "refused_setpoints",
    "last_refusal",
    "dwell_trips",
    "active",
)


class DriverStateError(ValueError):
    """A driver_state message that does not say a driver's state (a key missing or unreadable)."""


def write(report: DriverReport, hardware_id: str) -> DiagnosticStatus:
    """The message that says `report` (hardware_id: the driver's port(s))."""
    state = report.state
    if state.link is not LinkState.CONNECTED:
        level, message = DiagnosticStatus.ERROR, f"link {state.link.value}: {state.link_message}"
    elif state.faults:
        level, message = DiagnosticStatus.ERROR, f"board faults: {p.flag_names(state.faults)}"
    else:
        level, message = DiagnosticStatus.OK, "connected, no faults"
    values = {
        "link": state.link.value,
        "link_message": state.link_message,
        "faults": p.flag_names(state.faults),
        "refused_setpoints": str(state.refused_setpoints),
        "last_refusal": state.last_refusal,
        "dwell_trips": str(state.dwell_trips),
        "active": str(report.active).lower(),
    }
    return DiagnosticStatus(
        level=level,
        name=NAME,
        message=message,
        hardware_id=hardware_id,
        values=[KeyValue(key=k, value=values[k]) for k in KEYS],
    )


def read(msg: DiagnosticStatus) -> DriverReport:
    """The DriverReport a driver_state message says; DriverStateError if it says none."""
    values = {kv.key: kv.value for kv in msg.values}
    if missing := [key for key in KEYS if key not in values]:
        raise DriverStateError(f"driver_state without {', '.join(missing)}")
    try:
        state = HardwareState(
            LinkState(values["link"]),
            values["link_message"],
            _faults(values["faults"]),
            _count(values["refused_setpoints"]),
            values["last_refusal"],
            _count(values["dwell_trips"]),
        )
    except ValueError as exc:
        raise DriverStateError(f"driver_state unreadable: {exc}") from None
    if values["active"] not in ("true", "false"):
        raise DriverStateError(f"driver_state active is {values['active']!r}, not true/false")
    return DriverReport(state, values["active"] == "true")


def _faults(text: str) -> p.Fault:
    """The inverse of protocol.flag_names for faults."""
    if text == "none":
        return p.Fault(0)
    faults = p.Fault(0)
    for name in text.split("+"):
        if name not in p.Fault.__members__:
            raise ValueError(f"faults {text!r}: no fault is called {name!r}")
        faults |= p.Fault[name]
    return faults


def _count(text: str) -> int:
    if not text.isdigit():  # int() would also take '-1', ' 2', '1_000'
        raise ValueError(f"{text!r} is not a count")
    return int(text)
