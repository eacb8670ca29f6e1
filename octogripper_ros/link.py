"""The link's vocabulary: errors that name the port and the cause, its state, stats and settings."""

from __future__ import annotations

import errno
from dataclasses import dataclass
from enum import StrEnum


class DeviceError(RuntimeError):
    """A link problem; the message names the port and says what to do about it."""


class LinkLost(DeviceError):
    pass


class NoAnswer(DeviceError):
    pass


class WrongDevice(DeviceError):
    pass


class Superseded(DeviceError):
    """A setpoint dropped because a VENT overtook it: it must never arrive after the vent."""


class RequestRefused(DeviceError):
    def __init__(self, message: str, code: str) -> None:
        super().__init__(message)
        self.code = code


class LinkState(StrEnum):
    DISCONNECTED = "disconnected"
    CONNECTING = "connecting"  # the port is open and the handshake runs
    CONNECTED = "connected"


@dataclass
class LinkStats:
    telemetry_frames: int = 0
    telemetry_dropped: int = 0  # gaps in the board's telemetry sequence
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


@dataclass(frozen=True)
class BoardLimits:
    """The limits the host asks the board to enforce itself (the LIM request, in its order)."""

    max_inflation_kpa: float = 250.0
    ramp_kpa_per_s: float = 2000.0
    max_dwell_s: float = 120.0
    watchdog_timeout_ms: float = 500.0

    def to_fields(self) -> tuple[str, str, str, str]:
        return (
            f"{self.max_inflation_kpa:g}",
            f"{self.ramp_kpa_per_s:g}",
            f"{self.max_dwell_s:g}",
            f"{self.watchdog_timeout_ms:g}",
        )


@dataclass(frozen=True)
class LinkSettings:
    """How the host talks to every board it drives; field names are the driver's parameters."""

    baud: int = 115200
    ack_timeout_s: float = 0.2
    retries: int = 2  # resends after the first try
    heartbeat_period_s: float = 0.1
    reconnect_period_s: float = 0.5
    publish_rate_hz: float = 100.0  # the telemetry rate asked of the board (RATE)
    board_model_prefix: str = "octoboard"


def describe_open_error(port: str, exc: BaseException, present: list[str] | None = None) -> str:
    """Turn an OS error from opening a port into advice a user can act on.

    `present` lists the serial ports that do exist, for a port that does not.
    """
    err, text = getattr(exc, "errno", None), str(exc)
    if err == errno.ENOENT or "No such file" in text:
        found = ", ".join(present) if present else "none"
        return (
            f"serial port {port} does not exist (ports present: {found}): check the cable and "
            "the 'port' parameter; a /dev/serial/by-id/... name stays the same across replugs"
        )
    if err in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        return (
            f"permission denied opening {port}: add your user to the 'dialout' group "
            "(sudo usermod -aG dialout $USER, then log in again)"
        )
    # pyserial's exclusive open fails with EAGAIN when another process holds the port's lock.
    if err in (errno.EBUSY, errno.EAGAIN) or "busy" in text.lower() or "lock" in text.lower():
        return f"serial port {port} is in use by another process: close it there first"
    return f"cannot open serial port {port}: {exc}"
