"""The link's vocabulary: errors that name the port and the cause, and its state and settings."""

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


class RequestRefused(DeviceError):
    def __init__(self, message: str, code: str) -> None:
        super().__init__(message)
        self.code = code


class LinkState(StrEnum):
    DISCONNECTED = "disconnected"
    CONNECTING = "connecting"
    CONNECTED = "connected"


@dataclass
class LinkStats:
    telemetry_frames: int = 0
    telemetry_dropped: int = 0  # gaps in the board's telemetry sequence
    stale_frames: int = 0  # answers to no outstanding request, replayed telemetry
    timeouts: int = 0
    retries: int = 0
    refused: int = 0
    connects: int = 0
    last_error: str = ""


@dataclass(frozen=True)
class LinkSettings:
    port: str
    baud: int = 115200
    ack_timeout_s: float = 0.2
    retries: int = 2  # resends after the first try
    heartbeat_period_s: float = 0.1
    reconnect_period_s: float = 0.5
    telemetry_hz: float = 100.0
    required_lines: frozenset[str] = frozenset({"INF", "VAC"})
    expected_model_prefix: str = "octoboard"
    # Limits the board is asked to enforce itself: max kPa, ramp kPa/s, dwell s, watchdog ms.
    board_limits: tuple[float, float, float, float] = (250.0, 1000.0, 120.0, 500.0)


def describe_open_error(port: str, exc: BaseException) -> str:
    """Turn an OS error from opening a port into advice a user can act on."""
    err, text = getattr(exc, "errno", None), str(exc)
    if err == errno.ENOENT or "No such file" in text:
        return f"serial port {port} does not exist: check the cable and the 'port' parameter"
    if err in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        return (
            f"permission denied opening {port}: add your user to the 'dialout' group "
            "(sudo usermod -aG dialout $USER, then log in again)"
        )
    if err == errno.EBUSY or "busy" in text.lower():
        return f"serial port {port} is busy: another program has it open"
    return f"cannot open serial port {port}: {exc}"
