"""The handshake on every (re)connect, without I/O: ID, VENT, LIM, CLR, RATE, in that order.

The engine sends the requests it gets from here one at a time, like any other, with the same
timeouts and retries, and hands each answer back to `answered()`, which says what comes next:
more steps to queue (`Next`), a link to drop (`Failed`) or a link now up (`Connected`). Limits
changed while it runs (a maximum lowered then) are sent again, with RATE after them, before it
says connected.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import wire as p
from .checks import check_identity, parse_cleared
from .errors import RequestRefused, WrongDevice
from .events import Request, Role
from .settings import BoardLimits, LinkSettings


@dataclass(frozen=True)
class Next:
    """Queue these steps (none: wait for the answer to the one already queued)."""

    requests: tuple[Request, ...] = ()


@dataclass(frozen=True)
class Failed:
    """Drop the link with this message; the next try comes after the reconnect period."""

    message: str


@dataclass(frozen=True)
class Connected:
    """The board is identified, safe and set up: the link is connected, as `message` says."""

    message: str


Step = Next | Failed | Connected


def _step(kind: str, fields: tuple[str, ...] = ()) -> Request:
    return Request(kind, fields, role=Role.HANDSHAKE)


class Handshake:
    def __init__(self, port: str, settings: LinkSettings, required_lines: frozenset[str]) -> None:
        self.port = port
        self.settings = settings
        self.required_lines = required_lines
        self.identity: p.Identity | None = None  # who the last identified board said it was
        self.cleared = p.Fault(0)  # what the last handshake's CLR cleared
        self._connected_text = ""  # set when the board has identified itself
        self._limits_sent: tuple[str, ...] = ()  # the LIM fields this handshake sent

    def start(self) -> Request:
        """The first step on a port just opened."""
        return _step(p.Kind.IDENTIFY)

    def answered(
        self,
        request: Request,
        frame: p.Frame,
        refused: RequestRefused | None,
        limits: BoardLimits,
    ) -> Step:
        """What follows the answer `frame` to the step `request` (`refused`: it was an ERROR);
        `limits` are the ones the board must have before the link says connected."""
        if refused is not None:
            return Failed(f"{refused} (during the handshake)")
        kind = request.kind
        if kind == p.Kind.IDENTIFY:
            try:
                identity = check_identity(frame, self.port, self.settings, self.required_lines)
            except WrongDevice as exc:
                return Failed(str(exc))
            self.identity = identity
            self._connected_text = f"connected to {identity.model} on {self.port}"
            # Safe state first, then the board's own limits, then clear what it latched meanwhile.
            return Next(
                (
                    _step(p.Kind.VENT),
                    _step(p.Kind.SET_LIMITS, limits.to_fields()),
                    _step(p.Kind.CLEAR_FAULTS),
                    _step(p.Kind.SET_RATE, (f"{self.settings.publish_rate_hz:g}",)),
                )
            )
        if kind == p.Kind.SET_LIMITS:
            self._limits_sent = request.fields
        elif kind == p.Kind.CLEAR_FAULTS:
            self.cleared = parse_cleared(frame)
        elif kind == p.Kind.SET_RATE:
            if self._limits_sent != limits.to_fields():
                # set_limits while handshaking (a maximum lowered then) was refused as not
                # connected: the board gets the new limits before the link says connected.
                return Next(
                    (_step(p.Kind.SET_LIMITS, limits.to_fields()), _step(kind, request.fields))
                )
            text, cleared = self._connected_text, self.cleared
            if cleared:
                text += f" (board had latched faults {p.flag_names(cleared)}; cleared)"
            return Connected(text)
        return Next()

    def unanswered(self, request: Request, message: str, answered_before: bool) -> str:
        """Why the link drops when the step `request` got no answer after all its tries
        (`message` says that much); `answered_before`: this board has been connected before."""
        if request.kind != p.Kind.IDENTIFY:
            return message
        if answered_before:
            return (
                f"board on {self.port} stopped answering (it answered before): frozen, "
                "overloaded or restarting"
            )
        return (
            f"no answer from {self.port} at {self.settings.baud} baud: wrong baud rate, wrong "
            "device, or the board is not powered"
        )
