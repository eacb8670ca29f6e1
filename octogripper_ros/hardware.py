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

The inflation setpoint's own path (envelope, target, ramp, dwell, what the board was told) is
an InflationPath (inflation_path.py, no I/O): this class decides when it may go out and sends
it. The links as a set (built, viewed, vented and stopped) are board_links.py's; the value
types (Line, Sample, HardwareSettings, LinkView, the errors) are hardware_types.py's.

Threads: the caller's (the driver's executor) and each link's I/O thread, which calls back with
telemetry and link changes. The locking rule: every field either thread writes after
construction (the inflation path: its target, what the board was told, ramp, dwell, envelope;
the last samples, the board faults, the counters, commanding/stopping) is read and written only
under `_lock`; readers get it through a method or property that takes the lock. The lock is
never held while calling out (on_sample, on_event, on_link, a future's callbacks), and the one
call into a link made under it is `_send_inflation`'s, so that the commanding check and the INF
going out cannot be split by stop_commanding().
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import replace

from .board_faults import BoardFaults, vented_by_itself
from .board_links import build_links, link_views, unique, vent_and_stop, worst
from .driver_report import HardwareState
from .futures import failed, gather, then
from .hardware_types import (
    EventCallback,
    FaultLatched,
    HardwareSettings,
    Line,
    LinkCallback,
    LinkView,
    NotCommanding,
    Sample,
    SampleCallback,
)
from .inflation_path import InflationPath
from .link import LinkClient, LinkDown, LinkError, LinkState, Superseded, TransportFactory
from .link import wire as p
from .safety import SafetyEnvelope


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
        self._lock = threading.Lock()  # guards every field below (the module's locking rule)
        self._inflation = InflationPath(settings.envelope)
        self._last: dict[Line, Sample] = {}
        self._refused_setpoints = 0
        self._last_refusal = ""
        self._stopping = False
        self._commanding = False  # start_commanding() .. stop_commanding(): setpoints may go out
        self.clients: dict[Line, LinkClient] = build_links(  # fixed once built
            settings, transports, self._on_telemetry, self._on_link_state, clock
        )
        # Per port, as its telemetry last said.
        self._board_faults = BoardFaults(c.port for c in self.unique_clients)

    # --- lifecycle ---------------------------------------------------------------------------

    @property
    def unique_clients(self) -> list[LinkClient]:
        return unique(self.clients)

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
        return vent_and_stop(self.unique_clients, self.transports, confirm_s)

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
            return self._inflation.envelope

    @property
    def inflation_target_kpa(self) -> float:
        """Where the ramp is heading (0 once a setpoint is forgotten)."""
        with self._lock:
            return self._inflation.target_kpa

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
            return self._inflation.dwell_trips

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
            self._inflation.set_target(kpa)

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
            self._inflation.forget()

    def control_step(self, now: float) -> None:
        """Ramp the inflation setpoint toward its target and watch the dwell; call at ~50 Hz.

        Sends at most one setpoint at a time (a lower one may overtake: the safe direction)."""
        with self._lock:
            sample = self._last.get(Line.INFLATION)
            tripped = self._inflation.dwell_tripped(None if sample is None else sample.kpa, now)
            max_dwell_s = self._inflation.envelope.max_dwell_s
        if tripped:
            self.forget_setpoints()
            self._event("error", f"inflation held over {max_dwell_s:.0f} s: vented")
        with self._lock:
            value = self._inflation.step(now)
        if value is not None:
            self._send_inflation(value)

    def _send_inflation(self, value: float) -> None:
        client = self.clients[Line.INFLATION]
        with self._lock:
            # The one way an INF reaches the wire: only while commanding, on a link that is up.
            if not self._commanding or client.state is not LinkState.CONNECTED:
                return
            future = client.set_inflation(value)
            self._inflation.sent(future, value)
        future.add_done_callback(lambda f: self._inflation_answered(f, value))

    def lower_max_inflation(self, kpa: float) -> Future[str]:
        """Tighten max inflation now (loosening it takes a new configure); the host's envelope
        at once, the board's own LIM next (after lowering its setpoint, which LIM requires).
        Lowering never raises the setpoint: one the board was told above the new maximum comes
        down to it, one not known (after a vent) goes to 0. While not commanding the board was
        vented, and only the LIM goes out.

        Raises EnvelopeError, changing nothing, for a value above the present maximum."""
        with self._lock:
            first = self._inflation.lower_max(kpa)
        if first is not None:
            self._send_inflation(first)  # queued ahead of the LIM
        client = self.clients[Line.INFLATION]
        limits = replace(self.settings.board_limits, max_inflation_kpa=kpa)
        return then(client.set_limits(limits), lambda _answer: f"max inflation {kpa!r} kPa")

    def _inflation_answered(self, future: Future[float], value: float) -> None:
        error = future.exception()
        with self._lock:
            self._inflation.answered(future, value, ok=error is None)
        if error is not None and not isinstance(error, Superseded | LinkDown):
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
                if self.clients[Line.INFLATION].port == port:
                    self._inflation.handshake_vented()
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

    def state(self) -> HardwareState:
        link = worst(self.unique_clients)
        with self._lock:
            return HardwareState(
                link.state,
                link.state_message,
                self._board_faults.latched,
                self._refused_setpoints,
                self._last_refusal,
                self._inflation.dwell_trips,
            )

    @property
    def latched_faults(self) -> p.Fault:
        """Every board's latched faults together."""
        with self._lock:
            return self._board_faults.latched

    def links(self) -> list[LinkView]:
        """Each link as it is now (for diagnostics: nodes/driver_diagnostics.py words them)."""
        return link_views(self.clients, self.board_faults())


__all__ = ["GripperHardware"]
