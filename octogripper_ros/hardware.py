"""GripperHardware: the driver's logic without ROS.

It owns the link(s) to the board(s) — one board carrying both lines, or the regulator and the
vacuum generator on ports of their own — built on transports from the factory the caller picks
(a serial port, a simulated board, ...). It enforces the host side of the envelope (limits,
ramp, dwell), refuses what a board with a latched fault could not do, forgets every setpoint
when a link drops or a board vents by itself (nothing stale is ever replayed), and hands each
pressure sample to a callback. Nothing here waits on the wire: commands return futures. The ROS
node only converts between this and messages.

It commands the board only between `start_commanding()` and `stop_commanding()` (the driver's
lifecycle 'active'): outside that window nothing but VENT, LIM and the link's own housekeeping
(the handshake, heartbeats) reaches the wire, whatever the caller does.

Threads: the caller's (the driver's executor) and each link's I/O thread, which calls back with
telemetry and link changes. The locking rule: every field either thread writes after
construction (the targets and what the board was told, the ramp and dwell, the envelope, the
last samples, the board faults, the counters, commanding/stopping) is read and written only
under `_lock`; readers get it through a method or property that takes the lock. The lock is
never held while calling out (on_sample, on_event, on_link, a future's callbacks), and the one
call into a link made under it is `_send_inflation`'s, so that the commanding check and the INF
going out cannot be split by stop_commanding().
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, wait
from dataclasses import dataclass, field, replace
from enum import StrEnum

from .board_faults import BoardFaults, vented_by_itself
from .driver_report import DriverState
from .futures import failed, gather, then
from .link import (
    BoardLimits,
    LinkClient,
    LinkError,
    LinkLost,
    LinkSettings,
    LinkState,
    LinkStats,
    Superseded,
    TransportFactory,
)
from .link import wire as p
from .safety import DwellMonitor, EnvelopeError, RampLimiter, SafetyEnvelope

SETPOINT_RESEND_KPA = 0.1  # the wire resolution: smaller changes are not worth a frame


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


_LINK_ORDER = (LinkState.DISCONNECTED, LinkState.CONNECTING, LinkState.CONNECTED)


SampleCallback = Callable[[Sample], None]
EventCallback = Callable[[str, str], None]  # (severity 'info'|'warn'|'error', message)
LinkCallback = Callable[[str, LinkState, str], None]  # (port, state, message) on each change


class GripperHardware:
    def __init__(
        self,
        settings: HardwareSettings,
        transports: TransportFactory,
        on_sample: SampleCallback | None = None,
        on_event: EventCallback | None = None,
        on_link: LinkCallback | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        settings.envelope.check_vacuum(settings.vacuum_level_kpa)
        self.settings = settings
        self.transports = transports
        self.on_sample = on_sample
        self.on_event = on_event
        self.on_link = on_link  # if set, link changes go here instead of to on_event
        self.clock = clock
        self._lock = threading.Lock()  # guards every field below (the module's locking rule)
        self._envelope = settings.envelope
        self._target_kpa = 0.0
        # What the board last acknowledged; NaN = unknown, so the next step states 0 again.
        self._sent_inflation_kpa = math.nan
        self._inflight: tuple[Future[float], float] | None = None
        self._ramp = RampLimiter(self._envelope.ramp_kpa_per_s)
        self._dwell = DwellMonitor(self._envelope)
        # INF travels as %.1f: the largest value on that grid not above the max, so rounding
        # can never send a setpoint past max_inflation (which the board's LIM would refuse).
        self._wire_max_kpa = math.floor(self._envelope.max_inflation_kpa * 10 + 1e-9) / 10
        self._last: dict[Line, Sample] = {}
        self._refused_setpoints = 0
        self._last_refusal = ""
        self._dwell_trips = 0
        self._board_faults = BoardFaults()  # per port, as its telemetry last said
        self._stopping = False
        self.clients: dict[Line, LinkClient] = {}  # fixed once built
        self._commanding = False  # start_commanding() .. stop_commanding(): setpoints may go out
        self._build_links()

    # --- construction -----------------------------------------------------------------------

    def _build_links(self) -> None:
        s = self.settings
        if not s.vacuum_port:  # one board carries both lines
            client = self._client(s.port, frozenset(WIRE_LINE.values()))
            self.clients = dict.fromkeys(Line, client)
            return
        for line, port in ((Line.INFLATION, s.port), (Line.VACUUM, s.vacuum_port)):
            self.clients[line] = self._client(port, frozenset({WIRE_LINE[line]}))

    def _client(self, port: str, lines: frozenset[str]) -> LinkClient:
        transport = self.transports.transport(port, lines)
        name = transport.name
        self._board_faults.add(name)
        return LinkClient(
            transport,
            self.settings.link,
            self.settings.board_limits,
            lines,
            on_telemetry=lambda tel, t: self._on_telemetry(name, tel, t),
            on_state=lambda state, message: self._on_link_state(name, state, message),
            clock=self.clock,
        )

    # --- lifecycle ---------------------------------------------------------------------------

    @property
    def unique_clients(self) -> list[LinkClient]:
        return list({id(c): c for c in self.clients.values()}.values())

    def start(self) -> None:
        for client in self.unique_clients:
            client.start()

    def wait_connected(self, timeout: float) -> bool:
        return all(c.wait_connected(timeout) for c in self.unique_clients)

    def stop(self, confirm_s: float = 0.0) -> str:
        """Stop commanding, vent, close every link; say what became of the vent.

        The VENT is on the wire before the ports close; with `confirm_s` > 0 the boards' answers
        are awaited that long first (a process that ends says whether they came)."""
        with self._lock:
            self._stopping = True
        self._hold()
        self.forget_setpoints()
        # Each link as it was, and its VENT (failed at once where the link is not up).
        links = [(client, client.state, client.vent()) for client in self.unique_clients]
        wait([vent for _client, _state, vent in links], timeout=confirm_s)
        outcomes = [(client.port, vent_outcome(vent, state)) for client, state, vent in links]
        for client, state, _vent in links:
            # A connected link's VENT above is queued: it goes before the port closes. One
            # still in its handshake gets its VENT from the engine as it stops.
            client.stop(vent=state is not LinkState.CONNECTED)
        self.transports.close()
        if len(outcomes) == 1:
            return outcomes[0][1]
        return "; ".join(f"{port}: {outcome}" for port, outcome in outcomes)

    @property
    def connected(self) -> bool:
        return all(c.state is LinkState.CONNECTED for c in self.unique_clients)

    @property
    def commanding(self) -> bool:
        """Setpoints may reach the board (between start_commanding and stop_commanding)."""
        with self._lock:
            return self._commanding

    @property
    def envelope(self) -> SafetyEnvelope:
        """The host's envelope now (lower_max_inflation tightens it)."""
        with self._lock:
            return self._envelope

    @property
    def inflation_target_kpa(self) -> float:
        """Where the ramp is heading (0 once a setpoint is forgotten)."""
        with self._lock:
            return self._target_kpa

    @property
    def refused_setpoints(self) -> int:
        with self._lock:
            return self._refused_setpoints

    @property
    def last_refusal(self) -> str:
        with self._lock:
            return self._last_refusal

    @property
    def dwell_trips(self) -> int:
        """Times the host's own dwell check vented the arm."""
        with self._lock:
            return self._dwell_trips

    def last_sample(self, line: Line) -> Sample | None:
        """The line's latest sample (None: none since start, or since its link was lost)."""
        with self._lock:
            return self._last.get(line)

    def board_faults(self) -> dict[str, p.Fault]:
        """Port -> the faults its board has latched, as its telemetry last said."""
        with self._lock:
            return self._board_faults.by_port()

    def start_commanding(self) -> None:
        """From now on setpoints may reach the board (the driver's lifecycle 'active')."""
        with self._lock:
            self._commanding = True

    def stop_commanding(self) -> Future[str]:
        """From now on only VENT, LIM and the link's housekeeping reach the board; vent now."""
        self._hold()
        return self.vent()

    def _hold(self) -> None:
        with self._lock:
            self._commanding = False

    def _check_commanding(self, what: str) -> None:
        if not self.commanding:
            raise NotCommanding(f"{what} refused: the driver is not commanding the board")

    # --- commands (validated; nothing outside the envelope is ever sent) --------------------

    def set_inflation_target(self, kpa: float) -> None:
        """Accept a new inflation target or raise EnvelopeError/LinkError, changing nothing."""
        self.envelope.check_inflation(kpa)  # a snapshot: it may only tighten meanwhile
        self._check_commanding(f"inflation setpoint {kpa!r} kPa")
        client = self.clients[Line.INFLATION]
        if client.state is not LinkState.CONNECTED:
            raise LinkError(f"inflation line is not connected: {self._link_text(Line.INFLATION)}")
        if kpa > 0.0:  # zero is the safe direction: always allowed
            self._check_no_fault(Line.INFLATION, f"inflation setpoint {kpa!r} kPa")
        with self._lock:
            self._target_kpa = kpa

    def refuse(self, message: str) -> None:
        """Count a refused setpoint (the caller tells the user: it knows how loudly)."""
        with self._lock:
            self._refused_setpoints += 1
            self._last_refusal = message

    def set_vacuum(self, on: bool) -> Future[str]:
        """Vacuum generator on (at vacuum_level_kpa) or off; the future says what was done."""
        level = self.settings.vacuum_level_kpa if on else 0.0
        try:
            self._check_commanding(f"vacuum {'on' if on else 'off'}")
            if on:
                self._check_no_fault(Line.VACUUM, "vacuum on")
        except LinkError as exc:
            return failed(exc)

        def answered(value: float) -> str:
            return f"vacuum {'on' if on else 'off'} ({value:.1f} kPa)"

        return then(self.clients[Line.VACUUM].set_vacuum(level), answered)

    @property
    def vacuum_on(self) -> bool:
        """The vacuum generator's state as its board last reported it."""
        sample = self.last_sample(Line.VACUUM)
        return sample is not None and p.Status.VACUUM_ON in sample.status

    def vent(self) -> Future[str]:
        """Both lines to zero now: targets first, so the ramp cannot re-inflate."""
        self.forget_setpoints()
        futures = [client.vent() for client in self.unique_clients]
        return gather(futures, lambda _answers: "both lines vented")

    def clear_faults(self) -> Future[str]:
        """Clear every board's latched faults; say which were set. The lines stay at zero."""
        try:
            self._check_commanding("clear_faults")
        except NotCommanding as exc:
            return failed(exc)
        futures = []
        for client in self.unique_clients:

            def cleared(bits: p.Fault, port: str = client.port) -> str:
                if bits:  # a board in a fault state: nothing the host asked before stands
                    self.forget_setpoints()
                with self._lock:
                    self._board_faults.clear(port)
                return p.flag_names(bits)

            futures.append(then(client.clear_faults(), cleared))
        return gather(futures, ", ".join)

    def forget_setpoints(self) -> None:
        """Void the inflation target (vacuum commands are one-shot: never re-sent anyway)."""
        with self._lock:
            self._target_kpa = 0.0
            self._sent_inflation_kpa = math.nan  # the next step tells the board 0 again
            # A setpoint still on its way is void too (a VENT overtakes it, a lost link fails
            # it): nothing may be judged against it any more.
            self._inflight = None
            self._ramp.reset()

    def control_step(self, now: float) -> None:
        """Ramp the inflation setpoint toward its target and watch the dwell; call at ~50 Hz.

        Sends at most one setpoint at a time (a lower one may overtake: the safe direction)."""
        with self._lock:
            sample = self._last.get(Line.INFLATION)
            tripped = sample is not None and self._dwell.exceeded(sample.kpa, now)
            if tripped:
                self._dwell_trips += 1
                self._dwell.reset()  # one trip; the timer starts again if it stays inflated
            max_dwell_s = self._envelope.max_dwell_s
        if tripped:
            self.forget_setpoints()
            self._event("error", f"inflation held over {max_dwell_s:.0f} s: vented")
        with self._lock:
            goal = min(self._target_kpa, self._wire_max_kpa)
            value = min(self._ramp.step(self._target_kpa, now), self._wire_max_kpa)
            inflight = self._inflight
            # Compared with what the board was last told: acknowledged, or still on its way.
            told = inflight[1] if inflight is not None else self._sent_inflation_kpa
            # Small steps are not worth a frame, but a ramp's last one is: else a ramp ending
            # 0.05 kPa short (timer jitter) would leave the board 0.1 kPa off for good.
            if value == told or (abs(value - told) < SETPOINT_RESEND_KPA and value != goal):
                return
            if inflight is not None and value > inflight[1]:
                return  # a rise waits for the board's answer; a fall goes at once
        self._send_inflation(value)

    def _send_inflation(self, value: float) -> None:
        client = self.clients[Line.INFLATION]
        with self._lock:
            # The one way an INF reaches the wire: only while commanding, on a link that is up.
            if not self._commanding or client.state is not LinkState.CONNECTED:
                return
            future = client.set_inflation(value)
            self._inflight = (future, value)
        future.add_done_callback(lambda f: self._inflation_answered(f, value))

    def lower_max_inflation(self, kpa: float) -> Future[str]:
        """Tighten max inflation now (loosening it takes a new configure); the host's envelope
        at once, the board's own LIM next (after lowering its setpoint, which LIM requires).
        Lowering never raises the setpoint: one the board was told above the new maximum comes
        down to it, one not known (after a vent) goes to 0. While not commanding the board was
        vented, and only the LIM goes out.

        Raises EnvelopeError, changing nothing, for a value above the present maximum."""
        with self._lock:
            present = self._envelope
            if kpa > present.max_inflation_kpa:
                raise EnvelopeError(
                    f"max_inflation_kpa can only be lowered while configured "
                    f"({present.max_inflation_kpa!r} -> {kpa!r})"
                )
            self._envelope = self._dwell.envelope = present.lowered(kpa)
            self._wire_max_kpa = wire_max = math.floor(kpa * 10 + 1e-9) / 10
            self._target_kpa = min(self._target_kpa, kpa)
            inflight = self._inflight
            # What the board was last told: still on its way, or acknowledged.
            told = inflight[1] if inflight is not None else self._sent_inflation_kpa
        if math.isnan(told):
            self._send_inflation(0.0)  # what the next control step would tell it anyway
        elif told > wire_max:
            self._send_inflation(wire_max)  # queued ahead of the LIM
        client = self.clients[Line.INFLATION]
        limits = replace(self.settings.board_limits, max_inflation_kpa=kpa)
        return then(client.set_limits(limits), lambda _answer: f"max inflation {kpa!r} kPa")

    def _inflation_answered(self, future: Future[float], value: float) -> None:
        # In order: an answer from before a forget is followed by the 0 sent after it.
        error = future.exception()
        with self._lock:
            if self._inflight is not None and self._inflight[0] is future:
                self._inflight = None
            if error is None:
                self._sent_inflation_kpa = value
        if error is not None and not isinstance(error, Superseded | LinkLost):
            self._event("warn", f"inflation setpoint not sent: {error}")

    def _check_no_fault(self, line: Line, what: str) -> None:
        port = self.clients[line].port
        with self._lock:
            faults = self._board_faults.of(port)
        if faults:
            raise FaultLatched(
                f"{what} refused: the board on {port} has {p.flag_names(faults)} latched "
                "(it vented by itself); call clear_faults, then command again"
            )

    # --- callbacks from the I/O threads -----------------------------------------------------

    def _on_telemetry(self, port: str, tel: p.Telemetry, host_time: float) -> None:
        with self._lock:
            new_faults = self._board_faults.report(port, tel.faults)
        if vented_by_itself(new_faults):
            # The board vented by itself: whatever the host asked before is void here too.
            self.forget_setpoints()
            self._event(
                "error",
                f"board on {port} vented on its own: {p.flag_names(new_faults)} latched; "
                "call clear_faults to command it again",
            )
        for line, value in ((Line.INFLATION, tel.inflation_kpa), (Line.VACUUM, tel.vacuum_kpa)):
            if value is None:
                continue
            sample = Sample(line, value, tel.board_time_ms, host_time, tel.status, tel.faults)
            with self._lock:
                self._last[line] = sample
            if self.on_sample is not None:
                self.on_sample(sample)

    def _on_link_state(self, port: str, state: LinkState, message: str) -> None:
        with self._lock:
            if state is LinkState.CONNECTED:
                self._board_faults.clear(port)  # the handshake cleared them
                if self.clients[Line.INFLATION].port == port and self._target_kpa == 0.0:
                    self._sent_inflation_kpa = 0.0  # the handshake vented it
            stopping = self._stopping
        if stopping:
            return
        if state is LinkState.DISCONNECTED:
            self.forget_setpoints()  # whatever was asked before the loss is void
            with self._lock:
                for line, client in self.clients.items():
                    if client.port == port:
                        self._last.pop(line, None)
        if self.on_link is not None:
            self.on_link(port, state, message)
        elif state is LinkState.DISCONNECTED:
            self._event("error", message)
        elif state is LinkState.CONNECTED:
            self._event("info", message)

    def _event(self, severity: str, message: str) -> None:
        if self.on_event is not None:
            self.on_event(severity, message)

    def _link_text(self, line: Line) -> str:
        client = self.clients[line]
        return f"{client.state.value}: {client.state_message}"

    def state(self) -> DriverState:
        worst = min(self.unique_clients, key=lambda c: _LINK_ORDER.index(c.state))
        with self._lock:
            return DriverState(
                worst.state,
                worst.state_message,
                self._board_faults.latched,
                self._refused_setpoints,
                self._last_refusal,
                self._dwell_trips,
            )

    @property
    def latched_faults(self) -> p.Fault:
        """Every board's latched faults together."""
        with self._lock:
            return self._board_faults.latched

    def links(self) -> list[LinkView]:
        """Each link as it is now (for diagnostics: nodes/driver_diagnostics.py words them)."""
        faults = self.board_faults()
        return [
            LinkView(
                client.port,
                tuple(line for line, c in self.clients.items() if c is client),
                client.state,
                client.state_message,
                replace(client.stats),  # copies: the counters go on on the I/O thread
                replace(client.decoder_stats),
                faults[client.port],
                client.identity,
            )
            for client in self.unique_clients
        ]


def vent_outcome(vent: Future[p.Frame], link: LinkState) -> str:
    """What became of a stop's VENT on a link that was `link`, in words for a log line."""
    if link is LinkState.CONNECTING:
        return "VENT sent during the link's handshake, not confirmed"
    if link is LinkState.DISCONNECTED:
        return "not vented (the link is down): the board vents by its own watchdog"
    if not vent.done():
        return "VENT sent, not yet confirmed by the board"
    if (error := vent.exception()) is not None:
        return f"VENT sent, not confirmed ({error})"
    return "vented (the board confirmed)"


__all__ = [
    "EnvelopeError",
    "FaultLatched",
    "GripperHardware",
    "HardwareSettings",
    "Line",
    "LinkView",
    "NotCommanding",
    "Sample",
    "vent_outcome",
]
