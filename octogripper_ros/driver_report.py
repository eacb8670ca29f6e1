"""What the driver tells whoever acts on its faults, as typed values (no ROS).

`HardwareState` is the hardware's own account (GripperHardware.state()); `DriverReport` adds the
node's lifecycle. The driver's driver_state topic carries a DriverReport: nodes/driver_state.py
writes it into the message and reads it back out, and the task node's DriverWatch
(task/driver_watch.py) acts on what it reads.
"""

from __future__ import annotations

from dataclasses import dataclass

from .link import LinkState
from .link import wire as p


@dataclass(frozen=True)
class HardwareState:
    """What users of the driver act on: is every link up, is a fault latched, what was refused."""

    link: LinkState  # the worst of the links
    link_message: str  # that link's
    faults: p.Fault  # latched on any board
    refused_setpoints: int
    last_refusal: str
    dwell_trips: int

    @property
    def healthy(self) -> bool:
        return self.link is LinkState.CONNECTED and not self.faults


# A driver with no port open (unconfigured, or after an error): no link at all.
NOT_CONFIGURED = HardwareState(
    LinkState.DISCONNECTED, "driver is not configured", p.Fault(0), 0, "", 0
)


@dataclass(frozen=True)
class DriverReport:
    """The driver's state and whether it commands and publishes (lifecycle 'active')."""

    state: HardwareState
    active: bool


__all__ = ["NOT_CONFIGURED", "DriverReport", "HardwareState"]
