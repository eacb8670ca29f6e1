"""What a link reports about itself: its state and its counters."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class LinkState(StrEnum):
    DISCONNECTED = "disconnected"
    CONNECTING = "connecting"  # the port is open and the handshake runs
    CONNECTED = "connected"


@dataclass
class LinkStats:
    telemetry_frames: int = 0
    telemetry_dropped: int = 0  # gaps in the board's telemetry sequence
    contact_frames: int = 0  # the board's contact decisions passed on (CON, section 15)
    contact_lost: int = 0  # gaps in the board's CON sequence
    contact_ignored: int = 0  # CON before the handshake ended, from a board without the feature,
    # or a repeat
    stale_frames: int = 0  # answers to no outstanding request, replayed telemetry
    timeouts: int = 0
    retries: int = 0
    refused: int = 0
    superseded: int = 0  # setpoints dropped because a VENT overtook them
    connects: int = 0
    restarts: int = 0  # board reboots detected from its telemetry clock
    completed: int = 0  # requests answered by their own OK or ERR
    last_error: str = ""
    callback_errors: int = 0  # a listener (telemetry, state) raised: counted, the link goes on
    last_callback_error: str = ""
