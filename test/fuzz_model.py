"""The protocol as docs/PROTOCOL.md sections 10 and 11 state it, written out independently of
link/engine.py and link/handshake.py: what every clean frame and every poll must do to a link,
and what one flipped bit costs. test/fuzz_harness.py drives the real LinkEngine and holds it to
this model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from octogripper_ros.link import LinkDown, LinkSettings, NoAnswer, Request
from octogripper_ros.link import wire as p

HALF = p.SEQ_MODULO // 2


@dataclass
class Pending:
    """The model's view of the request on the wire (`request` None for a heartbeat)."""

    kind: str
    request: Request | None
    tries: list[int] = field(default_factory=list)  # seq of each try, read off the wire
    deadline: float = 0.0
    answer: p.Frame | None = None
    lost_by: type | None = None  # LinkDown or NoAnswer once the link went down under it


@dataclass
class Expected:
    """What the model says the engine's counters must read."""

    frames_ok: int = 0  # frames the decoder passed on
    rejected: int = 0  # decoder rejections, plus TEL frames with broken fields
    stale: int = 0
    telemetry: int = 0
    dropped: int = 0
    garbage_bytes: int = 0  # lower bound of bytes_skipped
    completions: int = 0  # answered by their own OK/ERR (handshakes and heartbeats included)
    timeouts: int = 0
    retries: int = 0
    restarts: int = 0
    connects: int = 0
    lost_by_timeout: int = 0
    stale_requests: int = 0
    heartbeats: int = 0
    damaged_sent: int = 0
    damaged_identical: int = 0  # a CRC hex letter changed case: the same frame, legitimately
    delivered: list[p.Telemetry] = field(default_factory=list)


def classify_flip(line: bytes, index: int) -> tuple[bytes, int, bool]:
    """Flip one bit; return the bytes to send, the rejections they must cost, and whether the
    result is still the same frame. One flipped bit always breaks the CRC or the syntax; the
    only exception is a CRC hex letter changing case, which receivers must accept."""
    pos, bit = divmod(index % (len(line) * 8), 8)
    damaged = bytearray(line)
    damaged[pos] ^= 1 << bit
    new = damaged[pos]
    crc_start = len(line) - 5
    if pos >= crc_start and chr(line[pos]).lower() == chr(new).lower() and chr(new).isalpha():
        return bytes(damaged), 0, True
    data = bytes(damaged) + b"\n"  # end the damage here, so the next frame is untouched
    if pos == 0:
        return data, 0, False  # no '$': the decoder skips it all as noise
    if new == p.START:
        return data, 2, False  # a '$' mid-frame: the piece before and the piece after
    return data, 1, False


class ProtocolModel:
    """One link's state as the protocol defines it, and the counters it predicts."""

    def __init__(self, settings: LinkSettings) -> None:
        self.settings = settings
        self.expected = Expected()
        self.connected = False
        self.pending: Pending | None = None
        self.last_sent = -1e9
        self.last_tel: int | None = None
        self.last_ms: int | None = None
        self.reboot_candidate: p.Telemetry | None = None

    def connected_afresh(self) -> None:
        """A handshake has completed: nothing outstanding, the telemetry history forgotten."""
        self.expected.connects += 1
        self.connected, self.pending = True, None
        self.last_tel = self.last_ms = None  # forgotten on every (re)connect
        self.reboot_candidate = None

    def unanswered(self) -> Pending | None:
        pending = self.pending
        if pending is None or pending.answer is not None or pending.lost_by is not None:
            return None
        return pending

    def due(self, now: float) -> str | None:
        """What a poll at `now` must put on the wire: 'retry', 'lost' (nothing: the link is
        lost), 'heartbeat', or None (nothing)."""
        pending = self.unanswered()
        if pending is not None and now >= pending.deadline:
            return "retry" if len(pending.tries) <= self.settings.retries else "lost"
        if pending is None and now - self.last_sent >= self.settings.heartbeat_period_s:
            return "heartbeat"
        return None

    def tried(self, pending: Pending, frame: p.Frame, now: float) -> None:
        pending.tries.append(frame.seq)
        pending.deadline = now + self.settings.ack_timeout_s

    def timed_out(self, pending: Pending) -> None:
        """Its last try went unanswered: the link is lost."""
        self.expected.timeouts += 1
        self.expected.lost_by_timeout += 1
        pending.lost_by = NoAnswer
        self.connected = False

    def predict(self, frame: p.Frame) -> None:
        """A clean frame arrives."""
        e = self.expected
        e.frames_ok += 1
        if frame.kind == p.Kind.TELEMETRY:
            self._predict_telemetry(frame)
            return
        pending = self.unanswered() if self.connected else None
        own_try = pending is not None and frame.seq == pending.tries[-1]
        # An answer is this try's only if it carries its seq and, for OK, names its kind.
        answers = frame.kind == p.Kind.ERROR or (
            frame.kind == p.Kind.OK and pending is not None and frame.fields[:1] == (pending.kind,)
        )
        if own_try and answers:
            assert pending is not None
            pending.answer = frame
            e.completions += 1
        else:  # late, future, mismatched, or nothing outstanding: ignored (section 10)
            e.stale += 1

    def _predict_telemetry(self, frame: p.Frame) -> None:
        e = self.expected
        try:
            tel = p.Telemetry.from_frame(frame)
        except p.ProtocolError:
            e.rejected += 1  # exactly 5 well-formed fields, or nothing
            return
        if self.last_ms is not None and tel.board_time_ms + 1000 < self.last_ms:
            # The board's clock went back. One such frame is a replay, ignored; the next one
            # continuing it (seq +1..16, time forward by at most 1 s) confirms a reboot.
            first = self.reboot_candidate
            if (
                first is not None
                and 0 < (tel.seq - first.seq) % p.SEQ_MODULO <= 16
                and 0 <= tel.board_time_ms - first.board_time_ms <= 1000
            ):
                e.restarts += 1  # re-identify
                self.connected = False
                pending = self.unanswered()
                if pending is not None:
                    pending.lost_by = LinkDown
                return
            self.reboot_candidate = tel
            e.stale += 1
            return
        self.last_ms = tel.board_time_ms
        if self.last_tel is not None:
            gap = (tel.seq - self.last_tel) % p.SEQ_MODULO
            if gap == 0 or gap > HALF:
                e.stale += 1
                return
            e.dropped += gap - 1
        self.last_tel = tel.seq
        self.reboot_candidate = None
        e.telemetry += 1
        e.delivered.append(tel)
