"""Hostile byte streams for DeviceClient's read path, checked against a model of the protocol.

Shared by test/test_fuzz_device.py (hypothesis draws the operations) and bench/fuzz_protocol.py
(a seeded generator draws a million of them). The client is built without its thread and put in
the state a handshake leaves (CONNECTED, decoder clear); requests go out through its real
`_send` into a FakePort, and every byte comes in through the real `feed_bytes`.

An operation is a tuple `(name, mutation, x, y, garbage)`: `name` says which frame to build
(an answer to the current try, a late answer to an earlier try, a fresh or replayed TEL, ...),
`mutation` whether to send it clean, with one bit flipped, or cut short, and `x`/`y` pick the
details. The model (docs/PROTOCOL.md sections 10 and 11, written out independently of
device.py) predicts what every clean frame must do and how many rejections every damaged one
must cost. After each operation `check()` demands the client agree exactly: counters, the
telemetry handed to the callback, which request completed with which frame, the link state.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from octogripper_ros import protocol as p
from octogripper_ros.device import (
    DeviceClient,
    LinkLost,
    LinkSettings,
    LinkState,
    RequestRefused,
    _Pending,
)

NAMES = (
    "request",  # issue a request if none is outstanding (through the client's own _send)
    "timeout",  # the current try times out: the client resends it under a new seq
    "own",  # OK answer to the current try
    "err_own",  # ERR answer to the current try
    "stale",  # OK answer carrying an earlier try's seq (a late answer)
    "err_stale",  # ERR answer carrying an earlier try's seq
    "future",  # OK answer with a seq not yet used
    "wrong_kind",  # OK with the current seq whose first field names another kind
    "tel",  # fresh telemetry (seq advances by 1..4: drops; sometimes the time jumps)
    "bad_tel",  # telemetry with a good CRC but broken fields
    "replay",  # an earlier clean frame, byte for byte
    "dup",  # the last clean frame again
    "reboot",  # TEL of a board that just restarted: seq 0, time near 0
    "garbage",  # noise between frames (no '$')
)
MUTATIONS = ("none", "flip", "trunc")
REQUESTS: dict[str, tuple[str, ...]] = {
    "INF": ("120.0",),
    "VAC": ("-60.0",),
    "HB": (),
    "VENT": (),
    "CLR": (),
    "RATE": ("100",),
    "LIM": ("250", "1000", "120", "500"),
}
HISTORY = 64  # replays pick from this many recent clean frames
HALF = p.SEQ_MODULO // 2

Op = tuple[str, str, int, int, bytes]


class FakePort:
    """The serial port as the client sees it: keeps what the client wrote. Input comes only
    through feed_bytes, except while `answering`: then it plays a well-behaved board, so the
    client's own handshake can run when it reconnects."""

    def __init__(self) -> None:
        self.written: list[bytes] = []
        self.answering = False
        self._rx = bytearray()

    @property
    def in_waiting(self) -> int:
        return len(self._rx)

    def write(self, data: bytes) -> int:
        self.written.append(data)
        if self.answering:
            for frame in p.FrameDecoder().feed(data):
                self._rx += p.encode(p.Frame(frame.seq, p.Kind.OK, _answer_fields(frame)))
        return len(data)

    def read(self, n: int) -> bytes:
        data = bytes(self._rx[:n])
        del self._rx[:n]
        return data

    def close(self) -> None:
        pass

    def cancel_read(self) -> None:
        pass


def _answer_fields(frame: p.Frame) -> tuple[str, ...]:
    if frame.kind == p.Kind.IDENTIFY:
        return p.Identity("octoboard-fuzz", "0", "1", frozenset({"INF", "VAC"})).to_fields()
    if frame.kind == p.Kind.CLEAR_FAULTS:
        return (frame.kind, "00")
    return (frame.kind, *frame.fields)


@dataclass
class Expected:
    """What the model says the client's counters must read."""

    frames_ok: int = 0  # frames the decoder passed on
    rejected: int = 0  # decoder rejections, plus TEL frames with broken fields
    stale: int = 0
    telemetry: int = 0
    dropped: int = 0
    garbage_bytes: int = 0  # lower bound of bytes_skipped
    completions: int = 0
    restarts: int = 0
    reconnects: int = 0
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


class ClientHarness:
    def __init__(self, host_seq: int = 0, tel_seq: int = 0) -> None:
        self.delivered: list[p.Telemetry] = []
        self.client = DeviceClient(
            LinkSettings(port="fuzz", retries=10**9), on_telemetry=self._on_telemetry
        )
        self.port = FakePort()
        self.client._serial = self.port  # type: ignore[assignment]
        self.client._open_port = lambda: self.port  # type: ignore[method-assign]
        self.segments = [0]  # where each connection's telemetry starts in `delivered`
        self.client._seq = host_seq % p.SEQ_MODULO
        self.client._set_state(LinkState.CONNECTED, "fuzz: as after a handshake")
        self.expected = Expected()
        self.history: list[p.Frame] = []
        self.tries: list[int] = []  # seq of every try put on the wire
        self.tel_seq = tel_seq % p.SEQ_MODULO
        self.board_ms = 50_000
        self.now = 0.0
        # model state
        self.m_connected = True
        self.m_pending: _Pending | None = None
        self.m_last_tel: int | None = None
        self.m_last_ms: int | None = None
        self.m_reboot_candidate: p.Telemetry | None = None
        self.m_answer: p.Frame | None = None  # frame the model says completed m_pending

    def _on_telemetry(self, tel: p.Telemetry, _now: float) -> None:
        self.delivered.append(tel)

    # --- operations --------------------------------------------------------------------------

    def apply(self, op: Op, chunk: int = 0) -> None:
        name, mutation, x, y, garbage = op
        self.now += 0.001
        if not self.m_connected:
            self._reconnect()  # what the I/O thread does half a second after a loss
        if name == "request":
            self._request(x)
            return
        if name == "timeout":
            if self.m_pending is not None and not self.m_pending.done.is_set():
                self.client._check_timeout(float("inf"))  # resend as a new try
                self._record_try()
            return
        if name == "garbage":
            noise = bytes(b for b in garbage if b != p.START)
            self.expected.garbage_bytes += len(noise)
            self._feed(noise, chunk)
            return
        frame = self._build(name, x)
        if frame is None:
            return
        line = p.encode(frame)
        if mutation == "none":
            self._deliver(frame, line, chunk)
        elif mutation == "flip":
            data, rejections, same = classify_flip(line, y)
            self.expected.damaged_sent += 1
            if same:
                self.expected.damaged_identical += 1
                self._deliver(frame, data, chunk)
            else:
                self.expected.rejected += rejections
                self._feed(data, chunk)
        else:  # cut short, anywhere from after the '$' to before the last CRC digit
            cut = 1 + y % (len(line) - 2)
            self.expected.damaged_sent += 1
            self.expected.rejected += 1
            self._feed(line[:cut] + b"\n", chunk)
        self.check()

    def _reconnect(self) -> None:
        sent = len(self.port.written)
        self.port.answering = True
        try:
            assert self.client._connect(), self.client.state_message
        finally:
            self.port.answering = False
        handshake = self.port.written[sent:]
        for i in range(len(handshake)):
            self.tries.append(p.FrameDecoder().feed(handshake[i])[0].seq)
        e = self.expected
        e.frames_ok += len(handshake)  # one answer each, all good
        e.reconnects += 1
        self.m_connected, self.m_pending, self.m_answer = True, None, None
        self.m_last_tel = self.m_last_ms = None  # forgotten on every (re)connect
        self.m_reboot_candidate = None
        self.segments.append(len(e.delivered))
        self.check()

    def _request(self, x: int) -> None:
        if not self.m_connected or self.client._current is not None:
            return
        kind = list(REQUESTS)[x % len(REQUESTS)]
        pending = _Pending(kind, REQUESTS[kind], generation=self.client._generation)
        self.client._send(pending)
        self.m_pending, self.m_answer = pending, None
        self._record_try()

    def _record_try(self) -> None:
        # The model reads the seq off the wire, not out of the client.
        sent = p.FrameDecoder().feed(self.port.written[-1])
        assert len(sent) == 1, "the client wrote something that is not one frame"
        self.tries.append(sent[0].seq)

    def _current_seq(self) -> int:
        return self.tries[-1] if self.tries else self.client._seq

    def _build(self, name: str, x: int) -> p.Frame | None:
        pending = self.m_pending if self.m_answer is None else None
        kind = pending.kind if pending is not None else "HB"
        seq = self._current_seq()
        if name in ("own", "err_own", "wrong_kind"):
            if name == "err_own":
                return p.Frame(seq, p.Kind.ERROR, ("RANGE", "fuzz"))
            if name == "wrong_kind":
                others = [k for k in REQUESTS if k != kind]
                return p.Frame(seq, p.Kind.OK, (others[x % len(others)],))
            return p.Frame(seq, p.Kind.OK, (kind, *REQUESTS.get(kind, ())))
        if name in ("stale", "err_stale"):
            earlier = self.tries[:-1]
            old = earlier[-1 - x % len(earlier)] if earlier else (seq - 1 - x % 5) % p.SEQ_MODULO
            if name == "err_stale":
                return p.Frame(old, p.Kind.ERROR, ("FAULT", "late"))
            return p.Frame(old, p.Kind.OK, (kind, *REQUESTS.get(kind, ())))
        if name == "future":
            return p.Frame((seq + 1 + x % 1000) % p.SEQ_MODULO, p.Kind.OK, (kind,))
        if name == "tel":
            step = 1 + x % 4
            self.tel_seq = (self.tel_seq + step) % p.SEQ_MODULO
            jump = ((x >> 11) % 16) * 150 if x & 0x700 == 0x700 else 0  # replays > 1 s old
            self.board_ms += step * 10 + jump
            status = p.Status((x >> 3) & 0x0F)
            faults = p.Fault((x >> 7) & 0x1F)
            tel = p.Telemetry(
                self.tel_seq, self.board_ms, (x % 3000) / 10, -(x % 800) / 10, status, faults
            )
            return tel.to_frame()
        if name == "bad_tel":
            broken = (
                ("1", "1.0", "2.0", "00"),  # 4 fields
                ("x1", "1.0", "2.0", "00", "00"),  # time not a number
                ("1", "nan", "2.0", "00", "00"),  # not finite
                ("1", "1.0", "2.0", "ZZ", "00"),  # status not hex
                ("1", "1.0", "2.0", "00", "00", "00"),  # 6 fields
            )
            return p.Frame(
                (self.tel_seq + 1) % p.SEQ_MODULO, p.Kind.TELEMETRY, broken[x % len(broken)]
            )
        if name == "reboot":
            self.tel_seq = x % 3
            self.board_ms = self.tel_seq * 10
            tel = p.Telemetry(self.tel_seq, self.board_ms, 0.0, 0.0, p.Status.VENTED, p.Fault(0))
            return tel.to_frame()
        if name in ("replay", "dup") and self.history:
            back = 0 if name == "dup" else x % len(self.history)
            return self.history[-1 - back]
        return None

    def _feed(self, data: bytes, chunk: int) -> None:
        step = chunk if chunk > 0 else max(1, len(data))
        for i in range(0, len(data), step):
            self.client.feed_bytes(data[i : i + step], self.now)

    def _deliver(self, frame: p.Frame, data: bytes, chunk: int) -> None:
        self._predict(frame)
        self.history = [*self.history[-(HISTORY - 1) :], frame]
        self._feed(data, chunk)

    # --- the model ---------------------------------------------------------------------------

    def _predict(self, frame: p.Frame) -> None:
        e = self.expected
        e.frames_ok += 1
        if frame.kind == p.Kind.TELEMETRY:
            self._predict_telemetry(frame)
            return
        # After a link loss nothing is outstanding: the request failed with LinkLost.
        pending = self.m_pending if self.m_answer is None and self.m_connected else None
        own_try = pending is not None and frame.seq == self._current_seq()
        # An answer is this try's only if it carries its seq and, for OK, names its kind.
        answers = frame.kind == p.Kind.ERROR or (
            frame.kind == p.Kind.OK and pending is not None and frame.fields[:1] == (pending.kind,)
        )
        if own_try and answers:
            self.m_answer = frame
        else:  # late, future, mismatched, or nothing outstanding: ignored (section 10)
            e.stale += 1
            return
        e.completions += 1

    def _predict_telemetry(self, frame: p.Frame) -> None:
        e = self.expected
        try:
            tel = p.Telemetry.from_frame(frame)
        except p.ProtocolError:
            e.rejected += 1  # exactly 5 well-formed fields, or nothing
            return
        if self.m_last_ms is not None and tel.board_time_ms + 1000 < self.m_last_ms:
            # The board's clock went back. One such frame is a replay, ignored; the next one
            # continuing it (seq +1..16, time forward by at most 1 s) confirms a reboot.
            first = self.m_reboot_candidate
            if (
                first is not None
                and 0 < (tel.seq - first.seq) % p.SEQ_MODULO <= 16
                and 0 <= tel.board_time_ms - first.board_time_ms <= 1000
            ):
                e.restarts += 1  # re-identify
                self.m_connected = False  # an unanswered request fails with LinkLost
                return
            self.m_reboot_candidate = tel
            e.stale += 1
            return
        self.m_last_ms = tel.board_time_ms
        if self.m_last_tel is not None:
            gap = (tel.seq - self.m_last_tel) % p.SEQ_MODULO
            if gap == 0 or gap > HALF:
                e.stale += 1
                return
            e.dropped += gap - 1
        self.m_last_tel = tel.seq
        self.m_reboot_candidate = None
        e.telemetry += 1
        if self.m_connected:
            e.delivered.append(tel)

    # --- the verdict -------------------------------------------------------------------------

    def check(self) -> None:
        c, e = self.client, self.expected
        dec = c.decoder.stats
        got = {
            "frames_ok": dec.frames_ok,
            "rejected": dec.rejected,
            "stale_frames": c.stats.stale_frames,
            "telemetry_frames": c.stats.telemetry_frames,
            "telemetry_dropped": c.stats.telemetry_dropped,
        }
        want = {
            "frames_ok": e.frames_ok,
            "rejected": e.rejected,
            "stale_frames": e.stale,
            "telemetry_frames": e.telemetry,
            "telemetry_dropped": e.dropped,
        }
        assert got == want, f"counters {got} != model {want}"
        assert dec.bytes_skipped >= e.garbage_bytes
        assert self.delivered == e.delivered, "the callback saw telemetry the model did not pass"
        for first, end in zip(self.segments, [*self.segments[1:], None], strict=True):
            tels = self.delivered[first:end]  # one connection: the seq only moves forward
            for older, newer in itertools.pairwise(tels):
                assert 0 < (newer.seq - older.seq) % p.SEQ_MODULO <= HALF, "TEL seq went back"
        assert (c.state is LinkState.CONNECTED) == self.m_connected, f"link {c.state.value}"
        pending = self.m_pending
        if pending is None:
            return
        answer = self.m_answer
        if answer is None and not self.m_connected:
            assert pending.done.is_set() and isinstance(pending.error, LinkLost), "not failed"
            assert pending.answer is None
        elif answer is None:
            assert not pending.done.is_set(), f"{pending.kind} completed by a frame not its own"
            assert c._current is pending
        elif answer.kind == p.Kind.OK:
            assert pending.done.is_set() and pending.answer == answer and pending.error is None
        else:
            assert pending.done.is_set() and isinstance(pending.error, RequestRefused)
            assert pending.error.code == answer.fields[0] and pending.answer is None
