"""LinkEngine: the host side of one board's protocol, as a state machine without I/O.

A transport (client.py) moves bytes and the engine decides, the way task/machine.py decides for
the task. Everything that happens reaches it as a call with the time:

    opened(now) / open_failed(message, now) / lost(reason, now)   what the port did
    feed(data, now)                                                bytes read from the port
    poll(now)                                                      time passing
    submit(request)                                                a request from a user

and each returns the events to carry out, in order (events.py: the requests and events, and why
the engine never completes a Future itself). A request's `future` so completes with its answer
frame or a LinkError.

The engine owns the connection's state, sequence numbers, ack timeouts and retries, heartbeats,
telemetry gaps and replays (checks.py judges them), and reboot detection; it drives the
handshake (handshake.py: ID, VENT, LIM, CLR, RATE) on every (re)connect. On a lost link every
queued or outstanding request fails and nothing is ever replayed on a later connection. A VENT
jumps the queue: it goes to the wire at once, even while another request is outstanding, and
every setpoint it overtakes is dropped so it can never land after the vent.
"""

from __future__ import annotations

import math
from collections import deque

from . import wire as p
from .checks import TelemetryOrder, Verdict
from .contact_report import FEATURE, ContactOrder, ContactReport
from .errors import LinkDown, LinkError, NoAnswer, RequestRefused, Superseded
from .events import (
    Close,
    ContactReceived,
    Event,
    Open,
    Request,
    Resolve,
    Role,
    StateChanged,
    TelemetryReceived,
    Write,
    vent_voids,
)
from .handshake import Connected, Failed, Handshake
from .settings import BoardLimits, LinkSettings
from .status import LinkState, LinkStats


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
        self.stats = LinkStats()
        self.decoder = p.FrameDecoder()
        self.generation = 0  # counts port openings; requests carry the one they were issued on
        self.connected_generation: int | None = None  # set only while CONNECTED
        self._port_open = False
        # When to ask for the port (again): inf while an Open is out, and once stopped.
        self._reopen_at = now
        self._queue: deque[Request] = deque()  # the handshake's steps, or the users' requests
        self._current: Request | None = None
        self._seq = seq % p.SEQ_MODULO
        self._last_sent: float  # set by every _send; read only once the link is up
        self._handshake = Handshake(port, settings, required_lines)
        self._telemetry = TelemetryOrder()
        self._contact = ContactOrder()

    @property
    def identity(self) -> p.Identity | None:
        """Who the last identified board said it was."""
        return self._handshake.identity

    @property
    def cleared_at_connect(self) -> p.Fault:
        """What the last handshake's CLR cleared."""
        return self._handshake.cleared

    # --- what the port did --------------------------------------------------------------------

    def opened(self, now: float) -> list[Event]:
        events: list[Event] = []
        self._port_open = True
        self.generation += 1
        self.decoder.reset()
        self._telemetry.reset()
        self._contact.reset()
        self._queue.append(self._handshake.start())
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
            events.append(Resolve(request.future, error=LinkDown(message)))
            return events
        if request.generation != self.generation:
            # Issued on a connection that is gone: it must never reach the board on this one.
            message = f"{self.port}: the link was re-established since {request.kind} was issued"
            events.append(Resolve(request.future, error=LinkDown(message)))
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
        for queued in [r for r in self._queue if vent_voids(r)]:
            self._queue.remove(queued)
            self._supersede(queued, events)
        current = self._current
        if current is not None and current.kind != p.Kind.VENT:
            self._current = None
            if current.role is Role.USER and vent_voids(current):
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
            elif frame.kind == p.Kind.CONTACT:
                self._on_contact(frame, now, events)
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
            events.append(Resolve(current.future, error=LinkDown(reason)))
        while self._queue:
            events.append(Resolve(self._queue.popleft().future, error=LinkDown(reason)))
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
            message = self._handshake.unanswered(current, message, bool(self.stats.connects))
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
        step = self._handshake.answered(request, frame, refused, self.limits)
        if isinstance(step, Failed):
            self._drop(step.message, now + self.settings.reconnect_period_s, events)
        elif isinstance(step, Connected):
            self.stats.connects += 1
            self._set_state(LinkState.CONNECTED, step.message, events)
        else:
            self._queue.extend(step.requests)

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

    def _on_contact(self, frame: p.Frame, now: float, events: list[Event]) -> None:
        try:
            report = ContactReport.from_frame(frame)
        except p.ProtocolError:
            self.decoder.stats.rejected_malformed += 1
            return
        identity = self._handshake.identity
        # As telemetry: nothing acted on before the handshake is done, and only from a board
        # that said it decides contact (a decision is a claim about the gripper's hold).
        if (
            self.state is not LinkState.CONNECTED
            or identity is None
            or (FEATURE not in identity.features)
        ):
            self.stats.contact_ignored += 1
            return
        lost = self._contact.judge(report)
        if lost is None:
            self.stats.contact_ignored += 1
            return
        self.stats.contact_lost += lost
        self.stats.contact_frames += 1
        events.append(ContactReceived(report, now))
