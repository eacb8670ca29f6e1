"""Wire format of the controller board's serial protocol (see docs/PROTOCOL.md).

A frame is one ASCII line::

    $<seq>,<KIND>[,<field>...]*<CRC>\\n

``seq`` is decimal 0..65535, ``KIND`` is upper-case letters, fields are printable ASCII without
``$ * ,``, and ``CRC`` is CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of the bytes between
``$`` and ``*``, as four upper-case hex digits. A ``\\r`` before the ``\\n`` is allowed.

This module is pure Python with no I/O: an encoder, a stream decoder that resynchronises after
garbage, and typed views of the frames the board and host exchange.
"""

from __future__ import annotations

import binascii
import math
from dataclasses import dataclass, field
from enum import IntFlag, StrEnum

START = ord("$")
END = ord("\n")
CRC_MARK = ord("*")
MAX_FRAME_LEN = 120  # bytes from '$' to '\n' inclusive; a board's line buffer can be fixed-size
SEQ_MODULO = 65536
PROTOCOL_VERSION = "1"

_FIELD_FORBIDDEN = frozenset(b"$*,\r\n")


class ProtocolError(ValueError):
    """A frame or field that does not follow the protocol."""


class ChecksumError(ProtocolError):
    """The frame is well formed but its checksum does not match its body."""


class Kind(StrEnum):
    """Frame kinds. Requests go host -> board; OK/ERR answer them with the request's seq."""

    IDENTIFY = "ID"
    HEARTBEAT = "HB"
    SET_INFLATION = "INF"
    SET_VACUUM = "VAC"
    VENT = "VENT"
    SET_RATE = "RATE"
    SET_LIMITS = "LIM"
    CLEAR_FAULTS = "CLR"
    OK = "OK"
    ERROR = "ERR"
    TELEMETRY = "TEL"
    CONTACT = "CON"  # a contact decision of a board with the CON feature (section 15)


class ErrorCode(StrEnum):
    """Why the board refused a request (first field of an ERR frame)."""

    UNKNOWN = "UNKNOWN"  # kind not understood
    ARGS = "ARGS"  # wrong number or format of fields
    RANGE = "RANGE"  # value outside the board's envelope
    NO_LINE = "NOLINE"  # this board does not carry that line
    FAULT = "FAULT"  # a latched fault blocks the request; send CLR first


class Status(IntFlag):
    """Status bits of a telemetry frame (hex field)."""

    INFLATING = 0x01  # inflation setpoint above zero
    VACUUM_ON = 0x02
    VENTED = 0x04  # both lines commanded to zero
    WATCHDOG_ARMED = 0x08  # a valid host frame has been seen since start or the last trip
    SEALED = 0x10  # the board's contact detector holds a seal (feature CON, section 15)


class Fault(IntFlag):
    """Latched fault bits of a telemetry frame (hex field); cleared by CLR."""

    OVERPRESSURE = 0x01  # measured inflation over the hard cap + 10 kPa: both lines vented
    WATCHDOG = 0x02  # host went quiet: the board vented both lines itself
    SENSOR = 0x04  # reserved: a pressure sensor reads out of its physical range
    LEAK = 0x08  # reserved: inflation cannot hold its setpoint
    DWELL = 0x10  # inflation held longer than the maximum dwell: inflation set to 0


def flag_names(flags: IntFlag) -> str:
    """'WATCHDOG+DWELL' style text for status or fault bits; 'none' when no bit is set."""
    return "+".join(member.name or "?" for member in type(flags) if member in flags) or "none"


@dataclass(frozen=True)
class Frame:
    seq: int
    kind: str
    fields: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not 0 <= self.seq < SEQ_MODULO:
            raise ProtocolError(f"sequence {self.seq} outside 0..{SEQ_MODULO - 1}")
        if not self.kind.isascii() or not self.kind.isalpha() or not self.kind.isupper():
            raise ProtocolError(f"frame kind {self.kind!r} must be upper-case ASCII letters")
        for value in self.fields:
            _check_field(value)


def _check_field(value: str) -> None:
    raw = value.encode("ascii", errors="replace")
    if not value.isascii() or any(b < 0x20 or b > 0x7E or b in _FIELD_FORBIDDEN for b in raw):
        raise ProtocolError(f"field {value!r} has a character the protocol reserves")


def crc16(payload: bytes) -> int:
    """CRC-16/CCITT-FALSE, the checksum of every frame."""
    return binascii.crc_hqx(payload, 0xFFFF)


def encode(frame: Frame) -> bytes:
    body = ",".join((str(frame.seq), frame.kind, *frame.fields)).encode("ascii")
    line = b"$" + body + b"*" + f"{crc16(body):04X}".encode("ascii") + b"\n"
    if len(line) > MAX_FRAME_LEN:
        raise ProtocolError(f"frame of {len(line)} bytes exceeds {MAX_FRAME_LEN}")
    return line


def check_request(kind: str, fields: tuple[str, ...]) -> None:
    """Raise ProtocolError unless this request can be framed with any sequence number."""
    encode(Frame(SEQ_MODULO - 1, kind, fields))  # the longest seq: 5 digits


def parse_line(line: bytes) -> Frame:
    """Parse one complete frame, '$' to '\\n' inclusive; raise ProtocolError if it is not one."""
    if len(line) > MAX_FRAME_LEN:
        raise ProtocolError("frame too long")
    if not line.startswith(b"$") or not line.endswith(b"\n"):
        raise ProtocolError("frame must start with '$' and end with newline")
    inner = line[1:-1]
    if inner.endswith(b"\r"):
        inner = inner[:-1]
    if len(inner) < 5 or inner[-5] != CRC_MARK:
        raise ProtocolError("missing '*CRC' trailer")
    body, crc_text = inner[:-5], inner[-4:]
    try:
        crc_value = int(crc_text.decode("ascii"), 16)
    except (UnicodeDecodeError, ValueError) as exc:
        raise ProtocolError(f"checksum {crc_text!r} is not hex") from exc
    if not all(c in b"0123456789ABCDEFabcdef" for c in crc_text):
        raise ProtocolError(f"checksum {crc_text!r} is not hex")
    if crc_value != crc16(body):
        raise ChecksumError(f"checksum {crc_text.decode()} does not match {crc16(body):04X}")
    try:
        text = body.decode("ascii")
    except UnicodeDecodeError as exc:
        raise ProtocolError("frame is not ASCII") from exc
    parts = text.split(",")
    if len(parts) < 2 or not parts[0].isdigit() or len(parts[0]) > 5:
        raise ProtocolError("frame must begin with a decimal sequence number and a kind")
    return Frame(int(parts[0]), parts[1], tuple(parts[2:]))


@dataclass
class DecoderStats:
    frames_ok: int = 0
    rejected_checksum: int = 0
    rejected_malformed: int = 0  # bad syntax, too long, or cut short by a new '$'
    bytes_skipped: int = 0  # garbage outside any frame

    @property
    def rejected(self) -> int:
        return self.rejected_checksum + self.rejected_malformed


@dataclass
class FrameDecoder:
    """Byte-stream decoder: feed it whatever the port gave, get back the valid frames.

    Garbage before a '$' is skipped; a frame cut short by a new '$' or running past
    MAX_FRAME_LEN is dropped and decoding resumes at the next '$'. Every rejection is counted.
    """

    stats: DecoderStats = field(default_factory=DecoderStats)
    _buffer: bytearray = field(default_factory=bytearray)

    def feed(self, data: bytes) -> list[Frame]:
        self._buffer.extend(data)
        frames: list[Frame] = []
        buf = self._buffer
        while buf:
            start = buf.find(b"$")
            if start < 0:
                self.stats.bytes_skipped += len(buf)
                buf.clear()
                break
            if start > 0:
                self.stats.bytes_skipped += start
                del buf[:start]
            end = buf.find(b"\n")
            restart = buf.find(b"$", 1, end if end >= 0 else len(buf))
            if restart > 0:  # a new frame began before this one ended: this one is lost
                self.stats.rejected_malformed += 1
                del buf[:restart]
                continue
            if end < 0:
                if len(buf) > MAX_FRAME_LEN:
                    self.stats.rejected_malformed += 1
                    del buf[:1]  # drop the '$'; resync at the next one
                    continue
                break  # wait for the rest of the frame
            line = bytes(buf[: end + 1])
            del buf[: end + 1]
            try:
                frames.append(parse_line(line))
            except ChecksumError:
                self.stats.rejected_checksum += 1
            except ProtocolError:
                self.stats.rejected_malformed += 1
            else:
                self.stats.frames_ok += 1
        return frames

    @property
    def pending_bytes(self) -> int:
        """Bytes held back as the start of a frame not complete yet (<= MAX_FRAME_LEN)."""
        return len(self._buffer)

    def reset(self) -> None:
        """Forget a partial frame (after the link was re-opened)."""
        self._buffer.clear()


# --- typed fields -------------------------------------------------------------------------


def format_kpa(value: float) -> str:
    if not math.isfinite(value):
        raise ProtocolError(f"pressure {value!r} is not a finite number")
    return f"{value + 0.0:.1f}"  # + 0.0 turns -0.0 into 0.0


def parse_number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError as exc:
        raise ProtocolError(f"{what} {text!r} is not a number") from exc
    if not math.isfinite(value):
        raise ProtocolError(f"{what} {text!r} is not finite")
    return value


def parse_optional_kpa(text: str, what: str) -> float | None:
    """Telemetry leaves a line's field empty when the board does not carry that line."""
    return None if text == "" else parse_number(text, what)


@dataclass(frozen=True)
class Telemetry:
    """A TEL frame: the board's time, both gauge pressures (kPa), status and faults."""

    seq: int
    board_time_ms: int
    inflation_kpa: float | None
    vacuum_kpa: float | None
    status: Status
    faults: Fault

    def to_frame(self) -> Frame:
        return Frame(
            self.seq,
            Kind.TELEMETRY,
            (
                str(self.board_time_ms),
                "" if self.inflation_kpa is None else format_kpa(self.inflation_kpa),
                "" if self.vacuum_kpa is None else format_kpa(self.vacuum_kpa),
                f"{int(self.status):02X}",
                f"{int(self.faults):02X}",
            ),
        )

    @classmethod
    def from_frame(cls, frame: Frame) -> Telemetry:
        if frame.kind != Kind.TELEMETRY or len(frame.fields) != 5:
            raise ProtocolError("telemetry needs 5 fields: time, inflation, vacuum, status, faults")
        time_text, inf_text, vac_text, status_text, fault_text = frame.fields
        if not time_text.isdigit():
            raise ProtocolError(f"board time {time_text!r} is not a non-negative integer")
        try:
            status = Status(int(status_text, 16))
            faults = Fault(int(fault_text, 16))
        except ValueError as exc:
            raise ProtocolError(f"status/fault bits {status_text!r}/{fault_text!r}") from exc
        return cls(
            frame.seq,
            int(time_text),
            parse_optional_kpa(inf_text, "inflation pressure"),
            parse_optional_kpa(vac_text, "vacuum pressure"),
            status,
            faults,
        )


@dataclass(frozen=True)
class Identity:
    """The board's answer to ID: model, firmware version, protocol version, its lines and the
    features it offers (a sixth field, absent on boards before them: section 8)."""

    model: str
    firmware: str
    protocol: str
    lines: frozenset[str]  # subset of {"INF", "VAC"}
    features: frozenset[str] = frozenset()  # e.g. {"CON"}; a host ignores the ones it lacks

    def to_fields(self) -> tuple[str, ...]:
        fields = (Kind.IDENTIFY, self.model, self.firmware, self.protocol, _joined(self.lines))
        return (*fields, _joined(self.features)) if self.features else fields

    @classmethod
    def from_fields(cls, fields: tuple[str, ...]) -> Identity:
        if len(fields) not in (5, 6) or fields[0] != Kind.IDENTIFY:
            raise ProtocolError(
                "identify answer needs: ID, model, firmware, protocol, lines[, features]"
            )
        lines = frozenset(fields[4].split("+")) if fields[4] else frozenset()
        if not lines <= {"INF", "VAC"}:
            raise ProtocolError(f"unknown lines {fields[4]!r}")
        features = frozenset(fields[5].split("+")) - {""} if len(fields) == 6 else frozenset()
        return cls(fields[1], fields[2], fields[3], lines, features)


def _joined(names: frozenset[str]) -> str:
    return "+".join(sorted(names))


def next_seq(seq: int) -> int:
    return (seq + 1) % SEQ_MODULO


def seq_distance(newer: int, older: int) -> int:
    """Forward distance from older to newer, modulo the sequence space."""
    return (newer - older) % SEQ_MODULO
