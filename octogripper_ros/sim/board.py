"""The simulated controller board's firmware: protocol, its own safety, telemetry.

Pure logic over bytes and a time argument; `pty_runner` puts it behind a pseudo-terminal. It
behaves as the firmware described in docs/PROTOCOL.md: it answers every valid request with OK or
ERR (same seq), ignores frames that fail their checksum, streams TEL frames, clamps nothing
silently (out-of-range is refused), ramps its regulator target, and vents both lines by itself
when the host's heartbeat stops.
"""

from __future__ import annotations

import bisect
from collections import deque
from dataclasses import dataclass, field, replace

from ..link import wire as p
from ..safety import DwellMonitor, RampLimiter, SafetyEnvelope
from . import board_spec as spec
from . import float32
from .board_contact import FEATURE, BoardContact
from .board_spec import MAX_ERROR_TEXT
from .float32 import format_g, format_tenths
from .world import SimWorld

__all__ = ["MAX_ERROR_TEXT", "BoardConfig", "FaultInjection", "SimBoard", "fit_text"]


@dataclass(frozen=True)
class BoardConfig:
    model: str = "octoboard-sim"
    lines: frozenset[str] = frozenset({"INF", "VAC"})
    envelope: SafetyEnvelope = field(
        # The firmware's own ceilings; the host tightens them with LIM.
        default_factory=lambda: SafetyEnvelope(
            max_inflation_kpa=spec.MAX_INFLATION_KPA,
            min_vacuum_kpa=spec.VACUUM_FLOOR_KPA,
            ramp_kpa_per_s=spec.RAMP_KPA_PER_S,
            max_dwell_s=spec.MAX_DWELL_S,
            dwell_threshold_kpa=spec.DWELL_THRESHOLD_KPA,
        )
    )
    watchdog_timeout_ms: float = spec.DEFAULT_WATCHDOG_MS
    publish_rate_hz: float = spec.DEFAULT_TELEMETRY_HZ  # TEL rate from boot, until RATE
    # The board decides contact itself (feature CON, a vacuum line needed); False: a board from
    # before the feature (an ID of five fields, no CON frames, no SEALED bit).
    contact: bool = True


@dataclass
class FaultInjection:
    """Misbehaviour a test can switch on at any time."""

    frozen: bool = False  # the board stops reading, answering and streaming
    response_delay_s: float = 0.0  # every answer goes out this late
    corrupt_every: int = 0  # flip one byte in every n-th outgoing frame (0 = never)
    identity_model: str | None = None  # answer ID as some other device would
    no_dwell_limit: bool = False  # firmware that never trips DWELL: only the host's check acts


class SimBoard:
    def __init__(self, world: SimWorld, config: BoardConfig | None = None) -> None:
        self.world = world
        self.config = config or BoardConfig()
        self.faults_injected = FaultInjection()
        self.envelope = self.config.envelope
        self.decoder = p.FrameDecoder()
        self.ramp = RampLimiter(self.envelope.ramp_kpa_per_s)
        self.dwell = DwellMonitor(self.envelope)
        self.inflation_setpoint_kpa = 0.0
        self.vacuum_setpoint_kpa = 0.0
        self.publish_rate_hz = self.config.publish_rate_hz
        self.watchdog_timeout_ms = self.config.watchdog_timeout_ms
        self.faults = p.Fault(0)
        self.watchdog_armed = False
        self.last_host_frame: float | None = None
        self.max_inflation_seen_kpa = 0.0
        self.requests_handled = 0
        self.request_log: deque[str] = deque(maxlen=200)  # kinds received, newest last
        self.telemetry_times: list[float] | None = None  # set to a list to record TEL times
        # set to a list to record (arrival time, kind) of every request frame
        self.request_times: list[tuple[float, str]] | None = None
        self._tel_seq = 0
        self._next_telemetry = 0.0
        self._outbox: list[tuple[float, bytes]] = []  # (release time, bytes)
        self._frames_out = 0
        decides = self.config.contact and "VAC" in self.config.lines
        self.contact = BoardContact() if decides else None  # its own contact detector

    # --- inputs -----------------------------------------------------------------------------

    def receive(self, data: bytes, now: float) -> None:
        if self.faults_injected.frozen:
            return
        self._contact_to(now, before=True)  # the samples before the request, on the old setpoints
        self.world.advance_to(now)
        for frame in self.decoder.feed(data):
            self.last_host_frame = now
            self.watchdog_armed = True
            self.requests_handled += 1
            self.request_log.append(frame.kind)
            if self.request_times is not None:
                self.request_times.append((now, frame.kind))
            self._queue(self._answer(frame, now), now)

    def _answer(self, frame: p.Frame, now: float) -> p.Frame:
        try:
            fields = self._dispatch(frame, now)
        except _Refusal as refusal:
            return p.Frame(frame.seq, p.Kind.ERROR, (refusal.code, refusal.text))
        return p.Frame(frame.seq, p.Kind.OK, fields)

    def _dispatch(self, frame: p.Frame, now: float) -> tuple[str, ...]:
        kind, args = frame.kind, frame.fields
        if kind not in spec.REQUEST_FIELDS:
            raise _Refusal(p.ErrorCode.UNKNOWN, f"unknown request {kind}")
        if len(args) != spec.REQUEST_FIELDS[kind]:
            raise _Refusal(p.ErrorCode.ARGS, f"{kind} takes {spec.REQUEST_FIELDS[kind]} field(s)")
        values = tuple(self._number(a) for a in args)
        match kind:
            case p.Kind.IDENTIFY:
                identity = p.Identity(
                    self.faults_injected.identity_model or self.config.model,
                    spec.FIRMWARE_VERSION,
                    p.PROTOCOL_VERSION,
                    self.config.lines,
                    frozenset({FEATURE}) if self.contact else frozenset(),
                )
                return identity.to_fields()
            case p.Kind.HEARTBEAT:
                return (kind,)
            case p.Kind.SET_INFLATION:
                self.inflation_setpoint_kpa = self._inflation(values[0], args[0])
                return (kind, format_tenths(self.inflation_setpoint_kpa))
            case p.Kind.SET_VACUUM:
                self.vacuum_setpoint_kpa = self._vacuum(values[0], args[0])
                self.world.vacuum.level_kpa = self.vacuum_setpoint_kpa
                return (kind, format_tenths(self.vacuum_setpoint_kpa))
            case p.Kind.VENT:
                self._vent()
                return (kind,)
            case p.Kind.SET_RATE:
                if not 0.0 <= values[0] <= spec.MAX_TELEMETRY_HZ:
                    most = format_g(spec.MAX_TELEMETRY_HZ)
                    raise _Refusal(
                        p.ErrorCode.RANGE, f"rate {_sent(args[0])} Hz is outside 0..{most} Hz"
                    )
                self.publish_rate_hz = values[0]
                self._next_telemetry = now
                return (kind, format_g(self.publish_rate_hz))
            case p.Kind.SET_LIMITS:
                return self._set_limits(values, args)
            case p.Kind.CLEAR_FAULTS:
                cleared, self.faults = self.faults, p.Fault(0)
                return (kind, f"{int(cleared):02X}")
        raise _Refusal(p.ErrorCode.UNKNOWN, f"unknown request {kind}")  # pragma: no cover

    def _inflation(self, kpa: float, sent: str) -> float:
        """The setpoint if this board may take it; the checks and texts of board.c."""
        self._need_line("INF")
        if kpa != 0.0:  # zero is always allowed: it is the safe direction
            self._need_no_fault(p.Kind.SET_INFLATION)
        what = f"INF {_sent(sent)} kPa"
        if kpa < 0.0:
            raise _Refusal(p.ErrorCode.RANGE, f"{what} is below 0 (gauge)")
        if kpa > spec.MAX_INFLATION_KPA:
            cap = format_g(spec.MAX_INFLATION_KPA)
            raise _Refusal(p.ErrorCode.RANGE, f"{what} exceeds the hard cap {cap} kPa")
        if kpa > self.envelope.max_inflation_kpa:
            most = format_g(self.envelope.max_inflation_kpa)
            raise _Refusal(p.ErrorCode.RANGE, f"{what} exceeds the LIM maximum {most} kPa")
        return kpa

    def _vacuum(self, kpa: float, sent: str) -> float:
        self._need_line("VAC")
        if kpa != 0.0:
            self._need_no_fault(p.Kind.SET_VACUUM)
        what = f"VAC {_sent(sent)} kPa"
        if kpa > 0.0:
            raise _Refusal(p.ErrorCode.RANGE, f"{what} is above 0 (gauge)")
        floor = format_g(self.envelope.min_vacuum_kpa)
        if kpa < self.envelope.min_vacuum_kpa:
            raise _Refusal(p.ErrorCode.RANGE, f"{what} is deeper than the floor {floor} kPa")
        return kpa

    def _set_limits(self, values: tuple[float, ...], sent: tuple[str, ...]) -> tuple[str, ...]:
        max_kpa, ramp, dwell, watchdog_timeout_ms = values
        base = self.config.envelope
        # The host may tighten the board's limits, never loosen them past the firmware's own.
        fields = (
            ("max inflation", max_kpa, sent[0], "kPa", base.max_inflation_kpa),
            ("ramp", ramp, sent[1], "kPa/s", base.ramp_kpa_per_s),
            ("max dwell", dwell, sent[2], "s", base.max_dwell_s),
        )
        for what, value, text, unit, most in fields:
            if value > most:
                raise _Refusal(
                    p.ErrorCode.RANGE,
                    f"{what} {_sent(text)} {unit} exceeds the board's {format_g(most)} {unit}",
                )
        if not spec.WATCHDOG_MIN_MS <= watchdog_timeout_ms <= spec.WATCHDOG_MAX_MS:
            raise _Refusal(
                p.ErrorCode.RANGE,
                f"watchdog timeout {_sent(sent[3])} ms is outside "
                f"{format_g(spec.WATCHDOG_MIN_MS)}..{format_g(spec.WATCHDOG_MAX_MS)} ms",
            )
        if self.inflation_setpoint_kpa > max_kpa:
            raise _Refusal(
                p.ErrorCode.RANGE,
                f"INF setpoint {format_g(self.inflation_setpoint_kpa)} kPa is above the "
                f"new maximum {_sent(sent[0])} kPa",
            )
        for what, value, text, unit, _ in fields:
            if not value > 0.0:
                raise _Refusal(p.ErrorCode.RANGE, f"{what} {_sent(text)} {unit} must be above 0")
        envelope = replace(
            base,
            max_inflation_kpa=max_kpa,
            ramp_kpa_per_s=ramp,
            max_dwell_s=dwell,
            dwell_threshold_kpa=min(base.dwell_threshold_kpa, max_kpa / 2),
        )
        self.envelope = envelope
        self.ramp.ramp_kpa_per_s = ramp
        self.dwell.envelope = envelope  # keeps its timer: repeating LIM cannot reset the dwell
        self.watchdog_timeout_ms = watchdog_timeout_ms
        return (p.Kind.SET_LIMITS, *(format_g(v) for v in values))

    @staticmethod
    def _number(text: str) -> float:
        """A field as a board that computes in 32-bit floats (the reference firmware) takes it."""
        try:
            return float32.parse(text)
        except float32.NumberError as exc:
            raise _Refusal(p.ErrorCode.ARGS, str(exc)) from None

    def _need_line(self, line: str) -> None:
        if line not in self.config.lines:
            raise _Refusal(p.ErrorCode.NO_LINE, f"this board has no {line} line")

    def _need_no_fault(self, kind: str) -> None:
        if self.faults:
            raise _Refusal(
                p.ErrorCode.FAULT, f"{kind} refused: faults {p.flag_names(self.faults)} latched"
            )

    def _vent(self) -> None:
        self.inflation_setpoint_kpa = 0.0
        self.vacuum_setpoint_kpa = 0.0
        if "VAC" in self.config.lines:  # a board acts only on the lines it carries
            self.world.vacuum.level_kpa = 0.0

    # --- time -------------------------------------------------------------------------------

    def tick(self, now: float) -> bytes:
        """Run the firmware's periodic work up to now; return the bytes due on the wire."""
        if not self.faults_injected.frozen:
            self._contact_to(now)
            self._control(now)
            if self.publish_rate_hz > 0:
                # Firmware samples on a timer: a loop that woke late still owes each period
                # its frame (a short backlog at most; a long stall is lost, as on a real MCU).
                period = 1.0 / self.publish_rate_hz
                self._next_telemetry = max(self._next_telemetry, now - 4 * period)
                while now >= self._next_telemetry:
                    self._queue(self._telemetry(now), now)
                    self._next_telemetry += period
        return self._release(now)

    def next_deadline(self, now: float) -> float:
        """Latest time the runner may sleep until before calling tick again."""
        deadline = now + 0.005
        if self.publish_rate_hz > 0:
            deadline = min(deadline, self._next_telemetry)
        if self._outbox:
            deadline = min(deadline, self._outbox[0][0])
        return deadline

    def _contact_to(self, now: float, before: bool = False) -> None:
        if self.contact is not None:
            vacuum_on = self.vacuum_setpoint_kpa < 0
            for frame in self.contact.run_to(now, self.world, vacuum_on, before):
                self._queue(frame, now)

    def _control(self, now: float) -> None:
        world = self.world
        world.advance_to(now)
        quiet = (
            self.last_host_frame is None
            or now - self.last_host_frame > self.watchdog_timeout_ms / 1000.0
        )
        if self.watchdog_armed and quiet:
            self._vent()
            self.faults |= p.Fault.WATCHDOG
            self.watchdog_armed = False
        if "INF" not in self.config.lines:
            return  # the regulator is another board's (they may share one world)
        measured = world.inflation.pressure_kpa
        self.max_inflation_seen_kpa = max(self.max_inflation_seen_kpa, measured)
        if measured > spec.MAX_INFLATION_KPA + spec.OVERPRESSURE_MARGIN_KPA:
            self._vent()
            self.faults |= p.Fault.OVERPRESSURE
        if self.dwell.exceeded(measured, now) and not self.faults_injected.no_dwell_limit:
            self.inflation_setpoint_kpa = 0.0
            self.faults |= p.Fault.DWELL
        world.inflation.target_kpa = self.ramp.step(self.inflation_setpoint_kpa, now)

    def status(self) -> p.Status:
        """TEL's status bits now (PROTOCOL.md section 7)."""
        status = p.Status(0)
        if self.inflation_setpoint_kpa > 0:
            status |= p.Status.INFLATING
        if self.vacuum_setpoint_kpa < 0:
            status |= p.Status.VACUUM_ON
        if self.inflation_setpoint_kpa == 0 and self.vacuum_setpoint_kpa == 0:
            status |= p.Status.VENTED
        if self.watchdog_armed:
            status |= p.Status.WATCHDOG_ARMED
        if self.contact is not None and self.contact.sealed:
            status |= p.Status.SEALED
        return status

    def _telemetry(self, now: float) -> p.Frame:
        world = self.world
        status = self.status()
        lines = self.config.lines
        tel = p.Telemetry(
            seq=self._tel_seq,
            board_time_ms=int(now * 1000),
            inflation_kpa=world.read_inflation_kpa() if "INF" in lines else None,
            vacuum_kpa=world.read_vacuum_kpa() if "VAC" in lines else None,
            status=status,
            faults=self.faults,
        )
        self._tel_seq = p.next_seq(self._tel_seq)
        if self.telemetry_times is not None:
            self.telemetry_times.append(now)
        return tel.to_frame()

    # --- output -----------------------------------------------------------------------------

    def _queue(self, frame: p.Frame, now: float) -> None:
        data = p.encode(frame)
        self._frames_out += 1
        n = self.faults_injected.corrupt_every
        if n and self._frames_out % n == 0:
            flipped = bytearray(data)
            flipped[len(flipped) // 2] ^= 0x04
            data = bytes(flipped)
        late = frame.kind not in (p.Kind.TELEMETRY, p.Kind.CONTACT)  # an answer's delay
        release = now + (self.faults_injected.response_delay_s if late else 0.0)
        bisect.insort(self._outbox, (release, data), key=lambda item: item[0])  # after equals

    def _release(self, now: float) -> bytes:
        due = [data for t, data in self._outbox if t <= now]
        self._outbox = [(t, data) for t, data in self._outbox if t > now]
        return b"".join(due)


def fit_text(text: str) -> str:
    """ERR text as a field: the protocol's character set, at most 60 characters, and if it
    must be shortened, cut at a word boundary and marked, never mid-word."""
    text = "".join(c for c in text if c.isascii() and c.isprintable() and c not in "$*,")
    if len(text) <= MAX_ERROR_TEXT:
        return text
    cut = text[: MAX_ERROR_TEXT - 2].rsplit(" ", 1)[0].rstrip(" .;:")
    return cut + " ~"


def _sent(field: str) -> str:
    """A value the host sent, as it sent it (without surrounding spaces), for a refusal's text:
    never rounded into looking legal."""
    return field.strip(" ")


class _Refusal(Exception):
    def __init__(self, code: str, text: str) -> None:
        super().__init__(text)
        self.code = code
        self.text = fit_text(text)
