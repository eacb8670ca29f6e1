"""Hostile byte streams and time for the LinkEngine, checked against a model of the protocol.

Shared by test/test_fuzz_device.py (hypothesis draws the operations) and bench/fuzz_protocol.py
(a seeded generator draws a million of them). The engine is driven only through its public API
with an injected clock: it connects through its own handshake against a well-behaved board,
requests go in through `submit`, time through `poll`, and every byte through `feed`.

An operation is a tuple `(name, mutation, x, y, garbage)`: `name` says what happens (a frame to
build: an answer to the current try, a late answer to an earlier try, a fresh or replayed TEL,
...; or time passing until the current try times out; or a request), `mutation` whether a
frame goes clean, with one bit flipped, or cut short, and `x`/`y` pick the details. The model
(test/fuzz_model.py: docs/PROTOCOL.md sections 10 and 11, written out independently of
link/engine.py and link/handshake.py) predicts what every clean frame and every poll must do,
and how many rejections every damaged frame must cost. After each operation `check()` demands
the engine agree exactly: counters (frames, rejections, stale, telemetry, drops, timeouts,
retries, completions, restarts, connects), the telemetry it handed on, what it wrote, which
request completed with which frame or error, and the link state.
"""

from __future__ import annotations

import itertools

from fuzz_model import HALF, Expected, Pending, ProtocolModel, classify_flip

from octogripper_ros.link import (
    BoardLimits,
    Close,
    Event,
    LinkDown,
    LinkEngine,
    LinkSettings,
    LinkState,
    Open,
    Request,
    RequestRefused,
    Resolve,
    StateChanged,
    TelemetryReceived,
    Write,
)
from octogripper_ros.link import wire as p

NAMES = (
    "request",  # issue a request if none is outstanding
    "stale_request",  # a request issued on an earlier connection: must never be sent
    "timeout",  # time passes to the current try's deadline: a resend, or the link is lost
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
    "VENT": (),
    "CLR": (),
    "RATE": ("100",),
    "LIM": ("250", "1000", "120", "500"),
}
HISTORY = 64  # replays pick from this many recent clean frames
TICK_S = 0.001  # time each operation takes
SETTINGS = LinkSettings(ack_timeout_s=0.2, retries=2, heartbeat_period_s=0.02)
BOTH = frozenset({"INF", "VAC"})

Op = tuple[str, str, int, int, bytes]


def carry_out(events: list[Event]) -> list[Event]:
    """Complete the futures the events resolve, as the link's shell does; the events back."""
    for event in events:
        if isinstance(event, Resolve):
            event.apply()
    return events


def frames_written(events: list[Event]) -> list[p.Frame]:
    """The frames the engine's Write events carry, each one exactly one frame."""
    frames = []
    for event in events:
        if isinstance(event, Write):
            decoded = p.FrameDecoder().feed(event.data)
            assert len(decoded) == 1, "the engine wrote something that is not one frame"
            frames += decoded
    return frames


def board_answer(frame: p.Frame) -> p.Frame:
    """What a well-behaved board answers (the handshake runs against this)."""
    if frame.kind == p.Kind.IDENTIFY:
        fields = p.Identity("octoboard-fuzz", "0", "1", BOTH).to_fields()
    elif frame.kind == p.Kind.CLEAR_FAULTS:
        fields = (frame.kind, "00")
    else:
        fields = (frame.kind, *frame.fields)
    return p.Frame(frame.seq, p.Kind.OK, fields)


class ClientHarness:
    def __init__(self, host_seq: int = 0, tel_seq: int = 0) -> None:
        self.now = 0.0
        self.engine = LinkEngine("fuzz", SETTINGS, BoardLimits(), BOTH, self.now, seq=host_seq)
        self.delivered: list[p.Telemetry] = []
        self.segments: list[int] = []  # where each connection's telemetry starts in `delivered`
        self.wire: list[p.Frame] = []  # every frame the engine wrote
        self.closes = 0
        self.model = ProtocolModel(SETTINGS)
        self.history: list[p.Frame] = []
        self.tel_seq = tel_seq % p.SEQ_MODULO
        self.board_ms = 50_000
        self._connect()

    @property
    def expected(self) -> Expected:
        return self.model.expected

    # --- driving the engine -----------------------------------------------------------------

    def _run(self, events: list[Event]) -> list[p.Frame]:
        """Carry out events as a transport would; return the frames written."""
        written = frames_written(events)
        for event in events:
            match event:
                case TelemetryReceived(telemetry=tel):
                    self.delivered.append(tel)
                case Close():
                    self.closes += 1
                case Resolve():
                    event.apply()  # as the link's shell does (carry_out)
                case Write() | Open() | StateChanged():
                    pass
        self.wire += written
        if written:
            self.model.last_sent = self.now
        return written

    def _connect(self) -> None:
        """What the transport does when the engine asks to open: the handshake, answered."""
        assert self.engine.poll(self.now) == [Open()], "a lost link must be re-opened at once"
        frames = self._run(self.engine.opened(self.now))
        e = self.expected
        while frames:
            assert len(frames) == 1, "the handshake sends one request at a time"
            frames = self._run(self.engine.feed(p.encode(board_answer(frames[0])), self.now))
            e.frames_ok += 1
            e.completions += 1
        assert self.engine.state is LinkState.CONNECTED, self.engine.state_message
        self.model.connected_afresh()
        self.segments.append(len(e.delivered))
        self.check()

    def _poll(self) -> None:
        """Time passes to self.now: the model says what the engine must put on the wire."""
        model = self.model
        pending = model.unanswered()
        expect = model.due(self.now)
        written = self._run(self.engine.poll(self.now))
        e = self.expected
        if expect == "retry":
            assert pending is not None
            e.timeouts += 1
            e.retries += 1
            assert [f.kind for f in written] == [pending.kind], f"no resend of {pending.kind}"
            model.tried(pending, written[0], self.now)
        elif expect == "lost":
            assert pending is not None
            assert written == [] and self.engine.state is LinkState.DISCONNECTED
            model.timed_out(pending)
        elif expect == "heartbeat":
            e.heartbeats += 1
            assert [f.kind for f in written] == ["HB"], f"expected a heartbeat, got {written}"
            model.pending = Pending("HB", None)
            model.tried(model.pending, written[0], self.now)
        else:
            assert written == [], f"wrote {written} with nothing due"

    # --- operations --------------------------------------------------------------------------

    def apply(self, op: Op, chunk: int = 0) -> None:
        name, mutation, x, y, garbage = op
        if not self.model.connected:
            self._connect()  # what the I/O thread does right after a loss
        pending = self.model.unanswered()
        if name == "timeout" and pending is not None:
            self.now = max(self.now + TICK_S, pending.deadline)
        else:
            self.now += TICK_S
        self._poll()
        if not self.model.connected:
            self.check()
            return
        if name in ("request", "stale_request"):
            self._request(x, stale=name == "stale_request")
            self.check()
            return
        if name == "timeout":
            self.check()
            return
        if name == "garbage":
            noise = bytes(b for b in garbage if b != p.START)
            self.expected.garbage_bytes += len(noise)
            self._feed(noise, chunk)
            self.check()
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

    def _request(self, x: int, stale: bool) -> None:
        if self.model.unanswered() is not None:
            return
        kind = list(REQUESTS)[x % len(REQUESTS)]
        generation = self.engine.connected_generation
        assert generation is not None
        if stale:
            generation -= 1  # the connection before this one (0: before the first)
        request = Request(kind, REQUESTS[kind], generation=generation)
        self._run(self.engine.submit(request))
        written = self._run(self.engine.poll(self.now))
        if stale:
            self.expected.stale_requests += 1
            assert written == [], "a request from an earlier connection reached the wire"
            assert isinstance(request.future.exception(timeout=0), LinkDown)
            return
        assert [f.kind for f in written] == [kind], f"{kind} not sent at once: {written}"
        self.model.pending = Pending(kind, request)
        self.model.tried(self.model.pending, written[0], self.now)

    def _current_seq(self) -> int:
        pending = self.model.pending
        return pending.tries[-1] if pending is not None and pending.tries else self.wire[-1].seq

    def _build(self, name: str, x: int) -> p.Frame | None:
        pending = self.model.unanswered()
        kind = pending.kind if pending is not None else "HB"
        fields = REQUESTS.get(kind, ())
        seq = self._current_seq()
        if name in ("own", "err_own", "wrong_kind"):
            if name == "err_own":
                return p.Frame(seq, p.Kind.ERROR, ("RANGE", "fuzz"))
            if name == "wrong_kind":
                others = [k for k in REQUESTS if k != kind]
                return p.Frame(seq, p.Kind.OK, (others[x % len(others)],))
            return p.Frame(seq, p.Kind.OK, (kind, *fields))
        if name in ("stale", "err_stale"):
            earlier = [f.seq for f in self.wire if f.seq != seq]
            old = earlier[-1 - x % len(earlier)] if earlier else (seq - 1 - x % 5) % p.SEQ_MODULO
            if name == "err_stale":
                return p.Frame(old, p.Kind.ERROR, ("FAULT", "late"))
            return p.Frame(old, p.Kind.OK, (kind, *fields))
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
            written = self._run(self.engine.feed(data[i : i + step], self.now))
            assert written == [], f"the engine answered input with {written}"

    def _deliver(self, frame: p.Frame, data: bytes, chunk: int) -> None:
        self.model.predict(frame)
        self.history = [*self.history[-(HISTORY - 1) :], frame]
        self._feed(data, chunk)

    # --- the verdict -------------------------------------------------------------------------

    def check(self) -> None:
        engine, e = self.engine, self.expected
        dec, st = engine.decoder.stats, engine.stats
        got = {
            "frames_ok": dec.frames_ok,
            "rejected": dec.rejected,
            "stale_frames": st.stale_frames,
            "telemetry_frames": st.telemetry_frames,
            "telemetry_dropped": st.telemetry_dropped,
            "completed": st.completed,
            "timeouts": st.timeouts,
            "retries": st.retries,
            "restarts": st.restarts,
            "connects": st.connects,
            "closes": self.closes,
        }
        want = {
            "frames_ok": e.frames_ok,
            "rejected": e.rejected,
            "stale_frames": e.stale,
            "telemetry_frames": e.telemetry,
            "telemetry_dropped": e.dropped,
            "completed": e.completions,
            "timeouts": e.timeouts,
            "retries": e.retries,
            "restarts": e.restarts,
            "connects": e.connects,
            "closes": e.restarts + e.lost_by_timeout,
        }
        assert got == want, f"counters {got} != model {want}"
        assert dec.bytes_skipped >= e.garbage_bytes
        assert self.delivered == e.delivered, "telemetry handed on that the model did not pass"
        for first, end in zip(self.segments, [*self.segments[1:], None], strict=True):
            tels = self.delivered[first:end]  # one connection: the seq only moves forward
            for older, newer in itertools.pairwise(tels):
                assert 0 < (newer.seq - older.seq) % p.SEQ_MODULO <= HALF, "TEL seq went back"
        assert (engine.state is LinkState.CONNECTED) == self.model.connected, engine.state.value
        self._check_pending()

    def _check_pending(self) -> None:
        pending = self.model.pending
        if pending is None or pending.request is None:
            return
        future = pending.request.future
        answer = pending.answer
        if answer is None and pending.lost_by is not None:
            assert future.done() and isinstance(future.exception(timeout=0), pending.lost_by)
        elif answer is None:
            assert not future.done(), f"{pending.kind} completed by a frame not its own"
        elif answer.kind == p.Kind.OK:
            assert future.done() and future.result(timeout=0) == answer
        else:
            error = future.exception(timeout=0)
            assert isinstance(error, RequestRefused) and error.code == answer.fields[0]
