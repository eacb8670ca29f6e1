"""What GripperHardware (hardware.py) takes and hands out: its lines, settings, samples, link
views, callbacks and the refusals of its own (no ROS, no I/O, no state)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

from .link import BoardLimits, LinkError, LinkSettings, LinkState, LinkStats
from .link import wire as p
from .safety import SafetyEnvelope


class Line(StrEnum):
    INFLATION = "inflation"
    VACUUM = "vacuum"


WIRE_LINE = {Line.INFLATION: "INF", Line.VACUUM: "VAC"}


class FaultLatched(LinkError):
    """A command the board would refuse: it has a fault latched (clear_faults first)."""


class NotCommanding(LinkError):
    """A command while the hardware is not commanding the board (the driver is not active)."""


@dataclass(frozen=True)
class Sample:
    line: Line
    kpa: float  # gauge
    board_time_ms: int
    host_time: float  # the hardware's clock when the frame was decoded
    status: p.Status
    faults: p.Fault


@dataclass(frozen=True)
class HardwareSettings:
    port: str = "sim"
    vacuum_port: str = ""  # '' = the vacuum generator sits on the same board as the regulator
    link: LinkSettings = field(default_factory=LinkSettings)
    envelope: SafetyEnvelope = field(default_factory=SafetyEnvelope)
    vacuum_level_kpa: float = -80.0  # what "vacuum on" commands
    watchdog_timeout_ms: float = 500.0

    @property
    def board_limits(self) -> BoardLimits:
        e = self.envelope
        return BoardLimits(
            e.max_inflation_kpa, e.ramp_kpa_per_s, e.max_dwell_s, self.watchdog_timeout_ms
        )


@dataclass(frozen=True)
class LinkView:
    """One link to a board as it is now: its port, the lines it carries, its state and counts."""

    port: str
    lines: tuple[Line, ...]
    state: LinkState
    message: str  # the state's own words
    stats: LinkStats
    decoder: p.DecoderStats
    faults: p.Fault  # latched on its board
    identity: p.Identity | None  # the board's answer to ID (None: not heard yet)


SampleCallback = Callable[[Sample], None]
EventCallback = Callable[[str, str], None]  # (severity 'info'|'warn'|'error', message)
LinkCallback = Callable[[str, LinkState, str], None]  # (port, state, message) on each change

__all__ = [
    "WIRE_LINE",
    "EventCallback",
    "FaultLatched",
    "HardwareSettings",
    "Line",
    "LinkCallback",
    "LinkView",
    "NotCommanding",
    "Sample",
    "SampleCallback",
]
