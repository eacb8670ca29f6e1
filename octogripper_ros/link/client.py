"""LinkClient: one board's link = a LinkEngine (the protocol) + a Transport, on one thread.

The thread only moves bytes: it hands what it reads to the engine, carries out what the engine
returns (writes, opens and closes the port, completes the callers' futures), and sleeps until
the engine's next deadline or until a caller wakes it. Only that thread touches the engine:
callers' requests and new limits reach it through an inbox. Callers on any thread submit
requests and get a Future back at once; nothing here ever blocks a caller on the wire. `step()`
runs one iteration of that loop on the caller's thread with the caller's clock, for drivers that
run in simulated time (tests, benches).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from errno import ENOENT

from ..futures import then
from . import wire as p
from .checks import parse_cleared
from .contact_report import ContactReport
from .engine import LinkEngine
from .errors import LinkDown, LinkError, describe_open_error
from .events import (
    Close,
    ContactReceived,
    Event,
    Open,
    Request,
    Resolve,
    StateChanged,
    TelemetryReceived,
    Write,
)
from .settings import BoardLimits, LinkSettings
from .status import LinkState, LinkStats
from .transport import Transport, TransportError, present_ports

TelemetryCallback = Callable[[p.Telemetry, float], None]
ContactCallback = Callable[[ContactReport, float], None]
StateCallback = Callable[[LinkState, str], None]
Clock = Callable[[], float]
MAX_SLEEP_S = 0.5  # the loop looks at its stop flag at least this often


class LinkClient:
    def __init__(
        self,
        transport: Transport,
        settings: LinkSettings,
        limits: BoardLimits,
        required_lines: frozenset[str] = frozenset({"INF", "VAC"}),
        on_telemetry: TelemetryCallback | None = None,
        on_state: StateCallback | None = None,
        clock: Clock = time.monotonic,
        on_contact: ContactCallback | None = None,
    ) -> None:
        self.transport = transport
        self.settings = settings
        self.on_telemetry = on_telemetry
        self.on_state = on_state
        self.on_contact = on_contact  # a board's own contact decisions (feature CON)
        self.clock = clock
        self.engine = LinkEngine(transport.name, settings, limits, required_lines, clock())
        # From callers' threads to the I/O thread: requests, and limits for the engine to keep.
        self._inbox: deque[Request | BoardLimits] = deque()
        self._wakeup = threading.Event()
        self._stop = threading.Event()
        self._connected = threading.Event()
        self._thread: threading.Thread | None = None
        self._port_open = False
        self._flushed = False  # the thread made its last write after stop() asked it to

    # --- what the engine knows ------------------------------------------------------------------

    @property
    def port(self) -> str:
        return self.transport.name

    @property
    def state(self) -> LinkState:
        return self.engine.state

    @property
    def state_message(self) -> str:
        return self.engine.state_message

    @property
    def identity(self) -> p.Identity | None:
        return self.engine.identity

    @property
    def stats(self) -> LinkStats:
        return self.engine.stats

    @property
    def decoder_stats(self) -> p.DecoderStats:
        return self.engine.decoder.stats

    # --- lifecycle --------------------------------------------------------------------------------

    def start(self) -> None:
        self._stop.clear()
        self._flushed = False
        self._thread = threading.Thread(target=self._run, name=f"link {self.port}", daemon=True)
        self._thread.start()

    def stop(self, vent: bool = True) -> None:
        """Close the port; with `vent`, a VENT goes on the wire first if the port is open, the
        link up or still in its handshake (its answer is not awaited: the board's watchdog
        vents anyway once the host is gone)."""
        if vent and self.state is LinkState.CONNECTED:
            self.vent()
        self._stop.set()
        self._wake()
        thread = self._thread
        if thread is not None:
            thread.join(timeout=2.0)
        ended = thread is None or not (thread.is_alive() or self._flushed)
        if ended and self._port_open:
            # Stepped by hand, or the thread died before its last write: write what is queued
            # now (the VENT above).
            self._flush()
        self._perform(self.engine.shutdown("stopped", vent=vent))
        self._take_inbox()  # submitted as it stopped: fails now rather than never

    def wait_connected(self, timeout: float) -> bool:
        return self._connected.wait(timeout)

    # --- requests (any thread; never blocking) ----------------------------------------------------

    def submit(self, kind: str, *fields: str, urgent: bool = False) -> Future[p.Frame]:
        """Queue a request; the future completes with the answer frame or a LinkError."""
        generation = self.engine.connected_generation
        request = Request(
            kind, tuple(fields), generation=-1 if generation is None else generation, urgent=urgent
        )
        if generation is None:
            request.future.set_exception(
                LinkDown(f"{self.port}: link is {self.state.value}: {self.state_message}")
            )
            return request.future
        self._inbox.append(request)
        self._wake()
        return request.future

    def vent(self) -> Future[p.Frame]:
        """Both lines to zero: ahead of anything queued, even while a request is outstanding."""
        return self.submit(p.Kind.VENT, urgent=True)

    def set_inflation(self, kpa: float) -> Future[float]:
        """The future carries the setpoint the board echoed back."""
        return then(self.submit(p.Kind.SET_INFLATION, p.format_kpa(kpa)), _echoed)

    def set_vacuum(self, kpa: float) -> Future[float]:
        return then(self.submit(p.Kind.SET_VACUUM, p.format_kpa(kpa)), _echoed)

    def set_limits(self, limits: BoardLimits) -> Future[p.Frame]:
        """New limits for the board: sent now (LIM) and used by every later handshake, also
        while the link is down (the I/O thread hands them to the engine at its next turn,
        ahead of the LIM)."""
        self._inbox.append(limits)
        self._wake()
        return self.submit(p.Kind.SET_LIMITS, *limits.to_fields())

    def clear_faults(self) -> Future[p.Fault]:
        """The future carries the fault bits the board says it cleared."""
        return then(self.submit(p.Kind.CLEAR_FAULTS), parse_cleared)

    # --- the I/O loop -----------------------------------------------------------------------------

    def step(self) -> None:
        """One iteration of the I/O loop without waiting (for simulated time)."""
        self._iterate(wait=False)

    def _run(self) -> None:
        while not self._stop.is_set():
            self._iterate(wait=True)
        if self._port_open:
            self._flush()  # a last VENT asked for by stop() goes on the wire
        self._flushed = True

    def _flush(self) -> None:
        """Put what is queued on the wire now, reading nothing."""
        self._take_inbox()
        self._perform(self.engine.poll(self.clock()))

    def _take_inbox(self) -> None:
        """Hand the callers' requests and limits to the engine, in the order they came."""
        while self._inbox:
            item = self._inbox.popleft()
            if isinstance(item, BoardLimits):
                self.engine.set_limits(item)
            else:
                self._perform(self.engine.submit(item))

    def _wake(self) -> None:
        self._wakeup.set()
        self.transport.wake()

    def _iterate(self, wait: bool) -> None:
        engine = self.engine
        self._take_inbox()
        now = self.clock()
        self._perform(engine.poll(now))
        timeout = 0.0
        if wait and not self._inbox:
            timeout = min(MAX_SLEEP_S, max(0.0, engine.next_deadline() - now))
        if not self._port_open:
            if timeout > 0:
                self._wakeup.wait(timeout)
            self._wakeup.clear()
            return
        self._wakeup.clear()
        try:
            data = self.transport.read(timeout)
        except OSError as exc:
            self._perform(engine.lost(f"link to {self.port} lost: {exc}", self.clock()))
            return
        if data:
            # The inbox waits for the next turn: a VENT taken before this read's answer would
            # overtake the request that answer completes, and that request would go out again.
            self._perform(engine.feed(data, self.clock()))

    def _perform(self, events: list[Event]) -> None:
        pending = deque(events)
        while pending:
            match pending.popleft():
                case Write(data=data):
                    if not self._port_open:
                        continue  # the port failed under an earlier write of this batch
                    try:
                        self.transport.write(data)
                    except OSError as exc:
                        self._port_open = False
                        reason = f"link to {self.port} lost: {exc}"
                        pending.extend(self.engine.lost(reason, self.clock()))
                case Open():
                    pending.extend(self._open())
                case Close():
                    self._port_open = False
                    self.transport.close()
                case TelemetryReceived(telemetry=tel, host_time=host_time):
                    if self.on_telemetry is not None:
                        self._call("telemetry", self.on_telemetry, tel, host_time)
                case ContactReceived(report=report, host_time=host_time):
                    if self.on_contact is not None:
                        self._call("contact", self.on_contact, report, host_time)
                case StateChanged(state=state, message=message):
                    if state is not LinkState.CONNECTED:
                        self._connected.clear()
                    if self.on_state is not None:
                        self._call("state", self.on_state, state, message)
                    # Whoever waits for a connected link finds its listeners already told.
                    if state is LinkState.CONNECTED:
                        self._connected.set()
                case Resolve() as resolve:
                    resolve.apply()  # the caller's callbacks run here, on this thread

    def _call(self, what: str, callback: Callable[..., None], *args: object) -> None:
        """A listener's failure is counted, never the end of this thread: the thread carries
        every VENT, the last one at stop() too."""
        try:
            callback(*args)
        except Exception as exc:
            self.engine.stats.callback_errors += 1
            self.engine.stats.last_callback_error = f"{what} callback: {type(exc).__name__}: {exc}"

    def _open(self) -> list[Event]:
        try:
            self.transport.open()
        except TransportError as exc:
            return self.engine.open_failed(exc.strerror or str(exc), self.clock())
        except (OSError, ValueError) as exc:
            missing = isinstance(exc, FileNotFoundError) or getattr(exc, "errno", 0) == ENOENT
            message = describe_open_error(self.port, exc, present_ports() if missing else None)
            return self.engine.open_failed(message, self.clock())
        self._port_open = True
        return self.engine.opened(self.clock())


def _echoed(answer: p.Frame) -> float:
    """The value an OK answer echoes back (`INF,<value>`)."""
    try:
        return p.parse_number(answer.fields[1], f"{answer.fields[0]} echo")
    except (IndexError, p.ProtocolError) as exc:
        raise LinkError(f"malformed answer {answer}: {exc}") from exc
