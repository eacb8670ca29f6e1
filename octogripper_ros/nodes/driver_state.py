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
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..hardware import DriverState
from ..link import LinkState
from ..link import wire as p

TOPIC = "driver_state"
QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
NAME = "octogripper driver"


def state_message(state: DriverState | None, hardware_id: str, active: bool) -> DiagnosticStatus:
    """The message for a driver's state (None: not configured, no link at all)."""
    if state is None:
        state = DriverState(
            LinkState.DISCONNECTED, "driver is not configured", p.Fault(0), 0, "", 0
        )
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
        "active": str(active).lower(),
    }
    return DiagnosticStatus(
        level=level,
        name=NAME,
        message=message,
        hardware_id=hardware_id,
        values=[KeyValue(key=k, value=v) for k, v in values.items()],
    )


def read(msg: DiagnosticStatus) -> dict[str, str]:
    """The message's keys and values (what a subscriber acts on)."""
    return {kv.key: kv.value for kv in msg.values}
