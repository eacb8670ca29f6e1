"""What the link engine judges without state of its own: telemetry order, the board's identity.

`TelemetryOrder` follows one connection's TEL stream (docs/PROTOCOL.md section 10): a frame is
fresh (act on it, counting the frames dropped before it), stale (a repeat, an older frame, or one
replayed from more than a second ago), or the second frame of a board whose clock restarted.
"""

from __future__ import annotations

from enum import StrEnum

from . import wire as p
from .errors import WrongDevice
from .settings import LinkSettings

REPLAY_MS = 1000  # a TEL this far behind the last one is a replay, or the board rebooted
REBOOT_SEQ_WINDOW = 16  # a rebooted board's second frame follows its first within this


class Verdict(StrEnum):
    FRESH = "fresh"
    STALE = "stale"
    RESTARTED = "restarted"


def _continues(first: p.Telemetry, then: p.Telemetry) -> bool:
    """Does `then` follow `first` in one board's stream (a few drops allowed)?"""
    return (
        0 < p.seq_distance(then.seq, first.seq) <= REBOOT_SEQ_WINDOW
        and 0 <= then.board_time_ms - first.board_time_ms <= REPLAY_MS
    )


class TelemetryOrder:
    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """A new connection: nothing seen yet."""
        self._last_seq: int | None = None
        self._last_board_ms: int | None = None
        self._reboot_candidate: p.Telemetry | None = None

    def judge(self, tel: p.Telemetry) -> tuple[Verdict, int]:
        """The verdict on the next frame, and for a fresh one how many were dropped before it."""
        if self._last_board_ms is not None and tel.board_time_ms + REPLAY_MS < self._last_board_ms:
            # The board's clock went back: it rebooted and forgot our limits and rate, or this
            # is one replayed old frame. A rebooted board goes on counting from there, so act
            # on the second frame of the new clock; until then it is stale like any replay.
            first = self._reboot_candidate
            if first is not None and _continues(first, tel):
                return Verdict.RESTARTED, 0
            self._reboot_candidate = tel
            return Verdict.STALE, 0
        self._last_board_ms = tel.board_time_ms
        dropped = 0
        if self._last_seq is not None:
            gap = p.seq_distance(tel.seq, self._last_seq)
            if gap == 0 or gap > p.SEQ_MODULO // 2:
                return Verdict.STALE, 0  # repeated or older than the last: not acted on
            dropped = gap - 1
        self._last_seq = tel.seq
        self._reboot_candidate = None
        return Verdict.FRESH, dropped


def check_identity(
    frame: p.Frame, port: str, settings: LinkSettings, required_lines: frozenset[str]
) -> p.Identity:
    """The board's ID answer, or WrongDevice saying what is on `port` instead."""
    prefix = settings.board_model_prefix
    try:
        identity = p.Identity.from_fields(frame.fields)
    except p.ProtocolError as exc:
        raise WrongDevice(f"device on {port} gave a malformed identity: {exc}") from exc
    if not identity.model.startswith(prefix) or not required_lines <= identity.lines:
        raise WrongDevice(
            f"device on {port} identifies as '{identity.model}' with lines "
            f"{'+'.join(sorted(identity.lines)) or 'none'}; expected '{prefix}*' with "
            f"{'+'.join(sorted(required_lines))}: check the 'port' parameter"
        )
    if identity.protocol != p.PROTOCOL_VERSION:
        raise WrongDevice(
            f"board on {port} speaks protocol {identity.protocol}; this driver speaks "
            f"{p.PROTOCOL_VERSION}: update the firmware or the driver"
        )
    return identity


def parse_cleared(frame: p.Frame) -> p.Fault:
    """The fault bits a CLR answer says it cleared (none if the answer is malformed)."""
    try:
        return p.Fault(int(frame.fields[1], 16))
    except (IndexError, ValueError):
        return p.Fault(0)
