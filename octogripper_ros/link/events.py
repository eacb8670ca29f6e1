"""The words the link engine speaks: the requests it takes, the events it returns.

A user's or the engine's own `Request` goes in; what the engine decides comes out as events for
the shell (client.py) to carry out, in order: `Write(data)`, `Open()`, `Close(reason)`,
`TelemetryReceived(telemetry, host_time)`, `ContactReceived(report, host_time)`,
`StateChanged(state, message)` and `Resolve(future,
answer, error)`. The engine never completes a Future itself: completing one runs its caller's
callbacks, so the shell that carries out the events does it (`Resolve.apply()`), after the
engine's call has returned and its state is consistent.
"""

from __future__ import annotations

import math
from concurrent.futures import Future
from dataclasses import dataclass, field
from enum import StrEnum

from . import wire as p
from .contact_report import ContactReport
from .errors import LinkError
from .status import LinkState

SETPOINT_KINDS = frozenset({p.Kind.SET_INFLATION, p.Kind.SET_VACUUM})


class Role(StrEnum):
    USER = "user"  # its future tells the caller
    HANDSHAKE = "handshake"  # the engine acts on its answer itself
    HEARTBEAT = "heartbeat"  # only keeps the board's watchdog fed


@dataclass(eq=False)
class Request:
    """One request to the board; `future` completes with its answer or a LinkError."""

    kind: str
    fields: tuple[str, ...] = ()
    generation: int = 0  # the connection it was issued on; it is never sent on another
    urgent: bool = False  # VENT: to the wire now, ahead of everything queued
    future: Future[p.Frame] = field(default_factory=Future)
    role: Role = Role.USER
    seq: int = -1
    attempts: int = 0
    deadline: float = math.inf


def vent_voids(request: Request) -> bool:
    """A setpoint away from zero: a VENT that overtakes it must never be followed by it.
    (A zero setpoint is the vent's own direction: it still goes out, after the vent.)"""
    if request.kind not in SETPOINT_KINDS:
        return False
    try:
        return float(request.fields[0]) != 0.0  # NaN too: not zero
    except (IndexError, ValueError):
        return True  # not a setpoint the engine understands: not after a vent either


@dataclass(frozen=True)
class Write:
    data: bytes


@dataclass(frozen=True)
class Open:
    pass


@dataclass(frozen=True)
class Close:
    reason: str


@dataclass(frozen=True)
class TelemetryReceived:
    telemetry: p.Telemetry
    host_time: float


@dataclass(frozen=True)
class ContactReceived:
    """A contact decision the board made (CON, section 15), once the link is connected."""

    report: ContactReport
    host_time: float


@dataclass(frozen=True)
class StateChanged:
    state: LinkState
    message: str


@dataclass(frozen=True)
class Resolve:
    """A request is over: complete its caller's future with `answer`, or fail it with `error`."""

    future: Future[p.Frame]
    answer: p.Frame | None = None
    error: LinkError | None = None

    def apply(self) -> None:
        """Complete the future (the shell's job: its callbacks run here); one its caller has
        cancelled is left as it is."""
        if self.future.done() or not self.future.set_running_or_notify_cancel():
            return
        if self.error is not None:
            self.future.set_exception(self.error)
        else:
            assert self.answer is not None, "a request ends with its answer or an error"
            self.future.set_result(self.answer)


Event = Write | Open | Close | TelemetryReceived | ContactReceived | StateChanged | Resolve
