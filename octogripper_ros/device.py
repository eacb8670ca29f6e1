"""DeviceClient: the host side of one controller board's serial link (no ROS).

All serial I/O happens on one thread: it opens the port, identifies the board, puts it in a safe
state, streams telemetry to a callback, sends heartbeats, runs one request at a time with ack
timeouts and retries, and reconnects when the port vanishes or the board stops answering.
Callers on other threads use the blocking `request()` family.

On every (re)connect the board is vented and the telemetry rate and limits are set again; queued
or in-flight commands from before the loss are failed, never replayed.
"""

from __future__ import annotations

import contextlib
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import serial

from . import protocol as p
from .link import (
    DeviceError,
    LinkLost,
    LinkSettings,
    LinkState,
    LinkStats,
    NoAnswer,
    RequestRefused,
    WrongDevice,
    describe_open_error,
)

__all__ = [
    "DeviceClient",
    "DeviceError",
    "LinkLost",
    "LinkSettings",
    "LinkState",
    "LinkStats",
    "NoAnswer",
    "RequestRefused",
    "WrongDevice",
    "describe_open_error",
]


@dataclass
class _Pending:
    kind: str
    fields: tuple[str, ...]
    done: threading.Event = field(default_factory=threading.Event)
    answer: p.Frame | None = None
    error: DeviceError | None = None
    seq: int = -1
    attempts: int = 0
    deadline: float = 0.0
    generation: int = 0  # connection it was issued on; never sent on a later one


TelemetryCallback = Callable[[p.Telemetry, float], None]
StateCallback = Callable[[LinkState, str], None]


def _continues(first: p.Telemetry, then: p.Telemetry) -> bool:
    """Does `then` follow `first` in one board's stream (a few drops allowed)?"""
    return (
        0 < p.seq_distance(then.seq, first.seq) <= 16
        and 0 <= then.board_time_ms - first.board_time_ms <= 1000
    )


class DeviceClient:
    def __init__(
        self,
        settings: LinkSettings,
        on_telemetry: TelemetryCallback | None = None,
        on_state: StateCallback | None = None,
    ) -> None:
        self.settings = settings
        self.on_telemetry = on_telemetry
        self.on_state = on_state
        self.state = LinkState.DISCONNECTED
        self.state_message = "not started"
        self.identity: p.Identity | None = None
        self.stats = LinkStats()
        self.decoder = p.FrameDecoder()
        self._serial: serial.Serial | None = None
        self._queue: queue.Queue[_Pending] = queue.Queue()
        self._current: _Pending | None = None
        self._seq = 0
        self._last_sent = 0.0
        self._last_tel_seq: int | None = None
        self._last_board_ms: int | None = None
        self._reboot_candidate: p.Telemetry | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._connected = threading.Event()
        self._generation = 0
        self._heartbeat = False
        self._handshake_cleared = p.Fault(0)

    # --- lifecycle ---------------------------------------------------------------------------

    def start(self) -> None:
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._run, name=f"link {self.settings.port}", daemon=True
        )
        self._thread.start()

    def stop(self, vent: bool = True) -> None:
        """Vent the board (if reachable) and close the port."""
        if vent and self.state is LinkState.CONNECTED:
            with contextlib.suppress(DeviceError):
                self.request(p.Kind.VENT)
        self._stop.set()
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self._close("stopped")

    def wait_connected(self, timeout: float) -> bool:
        return self._connected.wait(timeout)

    # --- requests (any thread) ------------------------------------------------------------

    def request(self, kind: str, *fields: str, timeout: float | None = None) -> p.Frame:
        """Send one request and wait for its answer; raise DeviceError if there is none."""
        if self.state is not LinkState.CONNECTED:
            raise LinkLost(
                f"{self.settings.port}: link is {self.state.value}: {self.state_message}"
            )
        pending = _Pending(kind, tuple(fields), generation=self._generation)
        self._queue.put(pending)
        self._wake()
        s = self.settings
        limit = timeout if timeout is not None else s.ack_timeout_s * (s.retries + 1) + 1.0
        if not pending.done.wait(limit):
            raise NoAnswer(f"{s.port}: no answer to {kind} within {limit:.2f} s")
        if pending.error is not None:
            raise pending.error
        assert pending.answer is not None
        return pending.answer

    def set_inflation(self, kpa: float) -> float:
        answer = self.request(p.Kind.SET_INFLATION, p.format_kpa(kpa))
        return p.parse_number(answer.fields[1], "inflation setpoint")

    def set_vacuum(self, kpa: float) -> float:
        answer = self.request(p.Kind.SET_VACUUM, p.format_kpa(kpa))
        return p.parse_number(answer.fields[1], "vacuum setpoint")

    def vent(self) -> None:
        self.request(p.Kind.VENT)

    # --- the I/O thread ---------------------------------------------------------------------

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._serial is None:
                if not self._connect():
                    self._stop.wait(self.settings.reconnect_period_s)
                continue
            try:
                self._service()
            except (serial.SerialException, OSError) as exc:
                self._close(f"link to {self.settings.port} lost: {exc}")

    def _wake(self) -> None:
        ser = self._serial
        if ser is not None:
            with contextlib.suppress(Exception):
                ser.cancel_read()

    def _set_state(self, state: LinkState, message: str) -> None:
        changed = state is not self.state or message != self.state_message
        self.state, self.state_message = state, message
        if state is LinkState.CONNECTED:
            self._connected.set()
        else:
            self._connected.clear()
        if state is LinkState.DISCONNECTED:
            self.stats.last_error = message
        if changed and self.on_state is not None:
            self.on_state(state, message)

    def _connect(self) -> bool:
        s = self.settings
        self._set_state(LinkState.CONNECTING, f"opening {s.port}")
        try:
            self._serial = self._open_port()
        except (serial.SerialException, OSError, ValueError) as exc:
            self._serial = None
            self._set_state(LinkState.DISCONNECTED, describe_open_error(s.port, exc))
            return False
        self.decoder.reset()
        self._last_tel_seq = None
        self._last_board_ms = None
        self._reboot_candidate = None
        self._generation += 1
        try:
            self._handshake()
        except DeviceError as exc:
            self._close(str(exc))
            return False
        except (serial.SerialException, OSError) as exc:
            self._close(f"link to {s.port} lost during handshake: {exc}")
            return False
        self.stats.connects += 1
        cleared = self._handshake_cleared
        note = f" (board had latched faults {p.flag_names(cleared)}; cleared)" if cleared else ""
        self._set_state(
            LinkState.CONNECTED,
            f"connected to {self.identity.model if self.identity else '?'} on {s.port}{note}",
        )
        return True

    def _open_port(self) -> serial.Serial:
        # A method of its own so a test can put an in-memory port behind one client.
        s = self.settings
        return serial.Serial(s.port, s.baud, timeout=0.05, write_timeout=0.5, exclusive=True)

    def _handshake(self) -> None:
        s = self.settings
        try:
            answer = self._transact(p.Kind.IDENTIFY, ())
        except NoAnswer as exc:
            if self.stats.connects:  # it answered before: not a wiring problem
                raise NoAnswer(
                    f"board on {s.port} stopped answering (it answered before): frozen, "
                    "overloaded or restarting"
                ) from exc
            raise NoAnswer(
                f"no answer from {s.port} at {s.baud} baud: wrong baud rate, wrong device, "
                "or the board is not powered"
            ) from exc
        try:
            identity = p.Identity.from_fields(answer.fields)
        except p.ProtocolError as exc:
            raise WrongDevice(f"device on {s.port} gave a malformed identity: {exc}") from exc
        if not identity.model.startswith(s.expected_model_prefix) or not (
            s.required_lines <= identity.lines
        ):
            raise WrongDevice(
                f"device on {s.port} identifies as '{identity.model}' with lines "
                f"{'+'.join(sorted(identity.lines)) or 'none'}; expected "
                f"'{s.expected_model_prefix}*' with {'+'.join(sorted(s.required_lines))}: "
                "check the 'port' parameter"
            )
        if identity.protocol != p.PROTOCOL_VERSION:
            raise WrongDevice(
                f"board on {s.port} speaks protocol {identity.protocol}; this driver speaks "
                f"{p.PROTOCOL_VERSION}: update the firmware or the driver"
            )
        self.identity = identity
        # Safe state first, then the board's own limits, then clear what it latched meanwhile.
        self._transact(p.Kind.VENT, ())
        self._transact(p.Kind.SET_LIMITS, tuple(f"{v:g}" for v in s.board_limits))
        cleared = self._transact(p.Kind.CLEAR_FAULTS, ())
        try:
            self._handshake_cleared = p.Fault(int(cleared.fields[1], 16))
        except (IndexError, ValueError):
            self._handshake_cleared = p.Fault(0)
        self._transact(p.Kind.SET_RATE, (f"{s.telemetry_hz:g}",))

    def _transact(self, kind: str, fields: tuple[str, ...]) -> p.Frame:
        """Run one request on the I/O thread itself (used by the handshake)."""
        pending = _Pending(kind, fields, generation=self._generation)
        self._send(pending)
        while not pending.done.is_set():
            self._read_once()
            self._check_timeout(time.monotonic())
        if pending.error is not None:
            raise pending.error
        assert pending.answer is not None
        return pending.answer

    def _service(self) -> None:
        now = time.monotonic()
        if self._current is None:
            try:
                queued = self._queue.get_nowait()
            except queue.Empty:
                if now - self._last_sent >= self.settings.heartbeat_period_s:
                    self._send(_Pending(p.Kind.HEARTBEAT, ()), heartbeat=True)
            else:
                if queued.generation == self._generation:
                    self._send(queued)
                else:  # issued before the link was lost: never replay it
                    queued.error = LinkLost(f"{self.settings.port}: link was re-established")
                    queued.done.set()
        self._read_once()
        self._check_timeout(time.monotonic())

    def _send(self, pending: _Pending, heartbeat: bool = False) -> None:
        assert self._serial is not None
        self._seq = p.next_seq(self._seq)
        pending.seq = self._seq
        pending.attempts += 1
        pending.deadline = time.monotonic() + self.settings.ack_timeout_s
        self._current = pending
        self._heartbeat = heartbeat
        self._serial.write(p.encode(p.Frame(pending.seq, pending.kind, pending.fields)))
        self._last_sent = time.monotonic()

    def _check_timeout(self, now: float) -> None:
        pending = self._current
        if pending is None or now < pending.deadline:
            return
        self.stats.timeouts += 1
        if pending.attempts <= self.settings.retries:
            self.stats.retries += 1  # every request is idempotent: resending is safe
            self._send(pending, self._heartbeat)
            return
        self._current = None
        message = (
            f"{self.settings.port}: no answer to {pending.kind} after "
            f"{pending.attempts} tries ({self.settings.ack_timeout_s:.2f} s each)"
        )
        pending.error = NoAnswer(message)
        pending.done.set()
        if self.state is LinkState.CONNECTED:
            # A board that stops answering is as good as unplugged: re-open and re-identify.
            self._close(f"board on {self.settings.port} stopped answering")

    def _read_once(self) -> None:
        assert self._serial is not None
        waiting = self._serial.in_waiting
        data = self._serial.read(waiting if waiting else 1)
        if data:
            self.feed_bytes(data, time.monotonic())

    def feed_bytes(self, data: bytes, now: float) -> None:
        """Decode bytes read from the port and act on every valid frame (I/O thread only).

        The read path minus the port itself, so tests and bench/fuzz_protocol.py can drive it.
        """
        for frame in self.decoder.feed(data):
            self._dispatch(frame, now)

    def _dispatch(self, frame: p.Frame, now: float) -> None:
        if frame.kind == p.Kind.TELEMETRY:
            self._on_telemetry_frame(frame, now)
            return
        pending = self._current
        if (
            frame.kind not in (p.Kind.OK, p.Kind.ERROR)
            or pending is None
            or (frame.seq != pending.seq)
            # An OK naming another kind is not this request's answer (PROTOCOL.md section 10):
            # ignore it like any stale frame; the real answer or the retry still ends the try.
            or (frame.kind == p.Kind.OK and frame.fields[:1] != (pending.kind,))
        ):
            self.stats.stale_frames += 1  # a late answer to an earlier try, or a replay
            return
        self._current = None
        if frame.kind == p.Kind.ERROR:
            self.stats.refused += 1
            code = frame.fields[0] if frame.fields else "?"
            text = frame.fields[1] if len(frame.fields) > 1 else ""
            pending.error = RequestRefused(
                f"board on {self.settings.port} refused {pending.kind}: {code} {text}", code
            )
        else:
            pending.answer = frame
        pending.done.set()

    def _on_telemetry_frame(self, frame: p.Frame, now: float) -> None:
        try:
            tel = p.Telemetry.from_frame(frame)
        except p.ProtocolError:
            self.decoder.stats.rejected_malformed += 1
            return
        if self._last_board_ms is not None and tel.board_time_ms + 1000 < self._last_board_ms:
            # The board's clock went back: it rebooted and forgot our limits and rate, or this
            # is one replayed old frame. A rebooted board goes on counting from there, so act
            # on the second frame of the new clock; until then it is stale like any replay.
            first = self._reboot_candidate
            if first is not None and _continues(first, tel):
                self._close(f"board on {self.settings.port} restarted: re-identifying")
                return
            self._reboot_candidate = tel
            self.stats.stale_frames += 1
            return
        self._last_board_ms = tel.board_time_ms
        last = self._last_tel_seq
        if last is not None:
            gap = p.seq_distance(tel.seq, last)
            if gap == 0 or gap > p.SEQ_MODULO // 2:
                self.stats.stale_frames += 1  # repeated or older than the last: not acted on
                return
            self.stats.telemetry_dropped += gap - 1
        self._last_tel_seq = tel.seq
        self._reboot_candidate = None
        self.stats.telemetry_frames += 1
        # Readings before the handshake is done would let users act on a link not ready yet.
        if self.on_telemetry is not None and self.state is LinkState.CONNECTED:
            self.on_telemetry(tel, now)

    def _close(self, reason: str) -> None:
        ser, self._serial = self._serial, None
        if ser is not None:
            with contextlib.suppress(Exception):
                ser.close()
        # Nothing from before the loss may reach the board later: fail it all now.
        lost = LinkLost(reason)
        pending = self._current
        self._current = None
        if pending is not None:
            pending.error = pending.error or lost
            pending.done.set()
        while True:
            try:
                queued = self._queue.get_nowait()
            except queue.Empty:
                break
            queued.error = lost
            queued.done.set()
        self._set_state(LinkState.DISCONNECTED, reason)
