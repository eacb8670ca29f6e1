"""LinkEngine: the host side of one board's protocol, as a state machine without I/O.

A transport (client.py) moves bytes and the engine decides, the way task/machine.py decides for
the task. Everything that happens reaches it as a call with the time:

    opened(now) / open_failed(message, now) / lost(reason, now)   what the port did
    feed(data, now)                                                bytes read from the port
    poll(now)                                                      time passing
    submit(request)                                                a request from a user

and each returns the events to carry out, in order: `Write(data)`, `Open()`, `Close(reason)`,
`TelemetryReceived(telemetry, host_time)`, `StateChanged(state, message)` and `Resolve(future,
answer, error)`. The engine never completes a Future itself: completing one runs its caller's
callbacks, so the shell that carries out the events does it (`Resolve.apply()`), after the
engine's call has returned and its state is consistent. A request's `future` so completes with
its answer frame or a LinkError.

The engine owns sequence numbers, ack timeouts and retries, the handshake (ID, VENT, LIM, CLR,
RATE) on every (re)connect, heartbeats, telemetry gaps and replays, and reboot detection. On a
lost link every queued or outstanding request fails and nothing is ever replayed on a later
connection. A VENT jumps the queue: it goes to the wire at once, even while another request is
outstanding, and every setpoint it overtakes is dropped so it can never land after the vent.
"""

from __future__ import annotations

import math
from collections import deque
from concurrent.futures import Future
from dataclasses import dataclass, field
from enum import StrEnum

from . import wire as p
from .checks import TelemetryOrder, Verdict, check_identity, parse_cleared
from .errors import LinkError, LinkLost, NoAnswer, RequestRefused, Superseded, WrongDevice
from .settings import BoardLimits, LinkSettings
from .status import LinkState, LinkStats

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


Event = Write | Open | Close | TelemetryReceived | StateChanged | Resolve


def _vent_voids(request: Request) -> bool:
    """A setpoint away from zero: a VENT that overtakes it must never be followed by it.
    (A zero setpoint is the vent's own direction: it still goes out, after the vent.)"""
    if request.kind not in SETPOINT_KINDS:
        return False
    try:
        return float(request.fields[0]) != 0.0  # NaN too: not zero
    except (IndexError, ValueError):
        return True  # not a setpoint the engine understands: not after a vent either


class LinkEngine:
    def __init__(
        self,
        port: str,
        settings: LinkSettings,
        limits: BoardLimits,
        required_lines: frozenset[str],
        now: float = 0.0,
        seq: int = 0,
    ) -> None:
        """`seq` is the last sequence number used: the first frame carries the next one."""
        self.port = port
        self.settings = settings
        self.limits = limits
        self.required_lines = required_lines
        self.state = LinkState.DISCONNECTED
        self.state_message = "not started"
        self.identity: p.Identity | None = None
        self.stats = LinkStats()
        self.decoder = p.FrameDecoder()
        self.generation = 0  # counts port openings; requests carry the one they were issued on
        self.connected_generation: int | None = None  # set only while CONNECTED
        self.cleared_at_connect = p.Fault(0)  # what the last handshake's CLR cleared
        self._port_open = False
        # When to ask for the port (again): inf while an Open is out, and once stopped.
        self._reopen_at = now
        self._queue: deque[Request] = deque()  # the handshake's steps, or the users' requests
        self._current: Request | None = None
        self._seq = seq % p.SEQ_MODULO
        self._last_sent: float  # set by every _send; read only once the link is up
        self._connected_text: str  # set when the board has identified itself
        self._handshake_limits: tuple[str, ...] = ()  # the LIM fields this handshake sent
        self._telemetry = TelemetryOrder()

    # --- what the port did --------------------------------------------------------------------

    def opened(self, now: float) -> list[Event]:
        events: list[Event] = []
        self._port_open = True
        self.generation += 1
        self.decoder.reset()
        self._telemetry.reset()
        self._queue.append(Request(p.Kind.IDENTIFY, role=Role.HANDSHAKE))
        self._set_state(LinkState.CONNECTING, f"identifying the board on {self.port}", events)
        self._pump(now, events)
        return events

    def open_failed(self, message: str, now: float) -> list[Event]:
        events: list[Event] = []
        self._reopen_at = now + self.settings.reconnect_period_s
        # Every failed attempt is reported, the same cause again included: users count them.
        self._set_state(LinkState.DISCONNECTED, message, events, always=True)
        return events

    def lost(self, reason: str, now: float) -> list[Event]:
        events: list[Event] = []
        if self._port_open:
            self._drop(reason, now, events)
        return events

    def shutdown(self, reason: str = "stopped", vent: bool = False) -> list[Event]:
        """Stop for good: fail everything, close the port, never reopen it. With `vent`, a
        port still in its handshake gets a last VENT first (a connected one gets the caller's
        own, which can be answered)."""
        events: list[Event] = []
        if vent and self._port_open and self.state is LinkState.CONNECTING:
            self._send(Request(p.Kind.VENT), math.inf, events)  # never answered: the port closes
        self._drop(reason, math.inf, events)
        return events

    # --- requests ------------------------------------------------------------------------------

    def submit(self, request: Request) -> list[Event]:
        """Queue a request issued on `request.generation`; poll() or feed() will send it. The
        events resolve the requests it refused or dropped (a VENT drops the setpoints it
        overtakes)."""
        events: list[Event] = []
        if self.state is not LinkState.CONNECTED:
            message = f"{self.port}: link is {self.state.value}: {self.state_message}"
            events.append(Resolve(request.future, error=LinkLost(message)))
            return events
        if request.generation != self.generation:
            # Issued on a connection that is gone: it must never reach the board on this one.
            message = f"{self.port}: the link was re-established since {request.kind} was issued"
            events.append(Resolve(request.future, error=LinkLost(message)))
            return events
        try:
            p.check_request(request.kind, request.fields)
        except p.ProtocolError as exc:
            error = LinkError(f"{self.port}: cannot send: {exc}")
            events.append(Resolve(request.future, error=error))
            return events
        if not request.urgent:
            self._queue.append(request)
            return events
        for queued in [r for r in self._queue if _vent_voids(r)]:
            self._queue.remove(queued)
            self._supersede(queued, events)
        current = self._current
        if current is not None and current.kind != p.Kind.VENT:
            self._current = None
            if current.role is Role.USER and _vent_voids(current):
                self._supersede(current, events)
            elif current.role is Role.USER:
                current.attempts = 0
                self._queue.appendleft(current)  # idempotent: resent after the vent
        self._queue.appendleft(request)
        return events

    def set_limits(self, limits: BoardLimits) -> None:
        """The limits every later handshake sends (LIM), and that a handshake under way sends
        again before it says connected."""
        self.limits = limits

    def _supersede(self, request: Request, events: list[Event]) -> None:
        self.stats.superseded += 1
        error = Superseded(f"{self.port}: {request.kind} overtaken by VENT")
        events.append(Resolve(request.future, error=error))

    # --- bytes and time ------------------------------------------------------------------------

    def feed(self, data: bytes, now: float) -> list[Event]:
        events: list[Event] = []
        for frame in self.decoder.feed(data):
            if not self._port_open:
                break  # the rest was read from a link now closed
            if frame.kind == p.Kind.TELEMETRY:
                self._on_telemetry(frame, now, events)
            else:
                self._on_answer(frame, now, events)
        self._pump(now, events)
        return events

    def poll(self, now: float) -> list[Event]:
        events: list[Event] = []
        if not self._port_open:
            if now >= self._reopen_at:
                self._reopen_at = math.inf  # until opened() or open_failed() says how it went
                events.append(Open())
            return events
        self._check_timeout(now, events)
        self._pump(now, events)
        idle = self._current is None and self.state is LinkState.CONNECTED
        if idle and now - self._last_sent >= self.settings.heartbeat_period_s:
            self._send(Request(p.Kind.HEARTBEAT, role=Role.HEARTBEAT), now, events)
        return events

    def next_deadline(self) -> float:
        """When poll() has something to do next (the transport may sleep until then)."""
        if not self._port_open:
            return self._reopen_at
        if self._current is not None:
            return self._current.deadline
        if self._queue:
            return -math.inf
        if self.state is LinkState.CONNECTED:
            return self._last_sent + self.settings.heartbeat_period_s
        return math.inf

    # --- internals -----------------------------------------------------------------------------

    def _set_state(
        self, state: LinkState, message: str, events: list[Event], always: bool = False
    ) -> None:
        if state is self.state and message == self.state_message and not always:
            return
        self.state, self.state_message = state, message
        self.connected_generation = self.generation if state is LinkState.CONNECTED else None
        if state is LinkState.DISCONNECTED:
            self.stats.last_error = message
        events.append(StateChanged(state, message))

    def _drop(self, reason: str, reopen_at: float, events: list[Event]) -> None:
        """Close the port and fail everything: nothing from before the loss may reach the board."""
        was_open = self._port_open
        self._port_open = False
        current, self._current = self._current, None
        if current is not None:
            events.append(Resolve(current.future, error=LinkLost(reason)))
        while self._queue:
            events.append(Resolve(self._queue.popleft().future, error=LinkLost(reason)))
        self._reopen_at = reopen_at
        self._set_state(LinkState.DISCONNECTED, reason, events)
        if was_open:
            events.append(Close(reason))

    def _send(self, request: Request, now: float, events: list[Event]) -> None:
        self._seq = p.next_seq(self._seq)
        request.seq = self._seq
        request.attempts += 1
        request.deadline = now + self.settings.ack_timeout_s
        self._current = request
        self._last_sent = now
        events.append(Write(p.encode(p.Frame(request.seq, request.kind, request.fields))))

    def _pump(self, now: float, events: list[Event]) -> None:
        """Put the next queued request on the wire if nothing is outstanding."""
        if not self._port_open or self._current is not None:
            return
        while self._queue:
            request = self._queue.popleft()
            if not request.future.done():  # skip what its caller cancelled
                self._send(request, now, events)
                return

    def _check_timeout(self, now: float, events: list[Event]) -> None:
        current = self._current
        if current is None or now < current.deadline:
            return
        self.stats.timeouts += 1
        if current.attempts <= self.settings.retries:
            self.stats.retries += 1  # every request is idempotent: resending is safe
            self._send(current, now, events)
            return
        s = self.settings
        message = (
            f"{self.port}: no answer to {current.kind} after {current.attempts} tries "
            f"({s.ack_timeout_s:.2f} s each)"
        )
        if current.role is Role.HANDSHAKE:
            if current.kind == p.Kind.IDENTIFY and self.stats.connects:
                message = (
                    f"board on {self.port} stopped answering (it answered before): frozen, "
                    "overloaded or restarting"
                )
            elif current.kind == p.Kind.IDENTIFY:
                message = (
                    f"no answer from {self.port} at {s.baud} baud: wrong baud rate, wrong "
                    "device, or the board is not powered"
                )
            self._drop(message, now + s.reconnect_period_s, events)
            return
        self._current = None
        events.append(Resolve(current.future, error=NoAnswer(message)))
        # A board that stops answering is as good as unplugged: re-open and re-identify.
        self._drop(f"board on {self.port} stopped answering", now, events)

    def _on_answer(self, frame: p.Frame, now: float, events: list[Event]) -> None:
        current = self._current
        if (
            frame.kind not in (p.Kind.OK, p.Kind.ERROR)
            or current is None
            or frame.seq != current.seq
            # An OK naming another kind is not this request's answer (PROTOCOL.md section 10):
            # ignore it like any stale frame; the real answer or the retry still ends the try.
            or (frame.kind == p.Kind.OK and frame.fields[:1] != (current.kind,))
        ):
            self.stats.stale_frames += 1  # a late answer to an earlier try, or a replay
            return
        self._current = None
        self.stats.completed += 1
        refused = None
        if frame.kind == p.Kind.ERROR:
            self.stats.refused += 1
            code = frame.fields[0] if frame.fields else "?"
            text = ",".join(frame.fields[1:])  # a board that put ',' in its text: read it all
            refused = RequestRefused(
                f"board on {self.port} refused {current.kind}: {code} {text}".rstrip(), code
            )
        events.append(Resolve(current.future, frame, refused))
        if current.role is Role.HANDSHAKE:
            self._handshake_step(current, frame, refused, now, events)

    def _handshake_step(
        self,
        request: Request,
        frame: p.Frame,
        refused: RequestRefused | None,
        now: float,
        events: list[Event],
    ) -> None:
        retry = self.settings.reconnect_period_s
        if refused is not None:
            self._drop(f"{refused} (during the handshake)", now + retry, events)
            return
        kind = request.kind
        if kind == p.Kind.IDENTIFY:
            try:
                identity = check_identity(frame, self.port, self.settings, self.required_lines)
            except WrongDevice as exc:
                self._drop(str(exc), now + retry, events)
                return
            self.identity = identity
            self._connected_text = f"connected to {identity.model} on {self.port}"
            # Safe state first, then the board's own limits, then clear what it latched meanwhile.
            steps = [
                (p.Kind.VENT, ()),
                (p.Kind.SET_LIMITS, self.limits.to_fields()),
                (p.Kind.CLEAR_FAULTS, ()),
                (p.Kind.SET_RATE, (f"{self.settings.publish_rate_hz:g}",)),
            ]
            self._queue.extend(Request(k, f, role=Role.HANDSHAKE) for k, f in steps)
        elif kind == p.Kind.SET_LIMITS:
            self._handshake_limits = request.fields
        elif kind == p.Kind.CLEAR_FAULTS:
            self.cleared_at_connect = parse_cleared(frame)
        elif kind == p.Kind.SET_RATE:
            if self._handshake_limits != self.limits.to_fields():
                # set_limits while handshaking (a maximum lowered then) was refused as not
                # connected: the board gets the new limits before the link says connected.
                again = Request(p.Kind.SET_LIMITS, self.limits.to_fields(), role=Role.HANDSHAKE)
                self._queue.extend((again, Request(kind, request.fields, role=Role.HANDSHAKE)))
                return
            self.stats.connects += 1
            text, cleared = self._connected_text, self.cleared_at_connect
            if cleared:
                text += f" (board had latched faults {p.flag_names(cleared)}; cleared)"
            self._set_state(LinkState.CONNECTED, text, events)

    def _on_telemetry(self, frame: p.Frame, now: float, events: list[Event]) -> None:
        try:
            tel = p.Telemetry.from_frame(frame)
        except p.ProtocolError:
            self.decoder.stats.rejected_malformed += 1
            return
        verdict, dropped = self._telemetry.judge(tel)
        if verdict is Verdict.RESTARTED:
            self.stats.restarts += 1
            self._drop(f"board on {self.port} restarted: re-identifying", now, events)
            return
        if verdict is Verdict.STALE:
            self.stats.stale_frames += 1
            return
        self.stats.telemetry_dropped += dropped
        self.stats.telemetry_frames += 1
        # Readings before the handshake is done would let users act on a link not ready yet.
        if self.state is LinkState.CONNECTED:
            events.append(TelemetryReceived(tel, now))
