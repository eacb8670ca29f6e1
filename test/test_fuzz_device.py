"""The link under hostile input: stale, replayed, duplicated, damaged frames, noise and time.

The in-memory part drives the LinkEngine's public API (submit, poll, feed, with an injected
clock) with hypothesis-drawn operations and checks it against the model in fuzz_harness.py
after every one. The pty part plays the board itself over a real pseudo-terminal and throws
the same kinds of frames at a LinkClient while a request is outstanding.
"""

from __future__ import annotations

import os
import select
import threading
import time
import tty

import hypothesis_profiles  # noqa: F401 - settings for make mutants
from fuzz_harness import MUTATIONS, NAMES, ClientHarness, Op, carry_out, frames_written
from helpers import serial_client, wait_until
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from octogripper_ros.link import LinkState, Request
from octogripper_ros.link import wire as p

ops = st.tuples(
    st.sampled_from(NAMES),
    st.sampled_from(("none", *MUTATIONS)),  # clean frames twice as often
    st.integers(0, 2**16 - 1),
    st.integers(0, 2**16 - 1),
    st.binary(max_size=24),
)
seqs = st.one_of(st.integers(0, p.SEQ_MODULO - 1), st.integers(p.SEQ_MODULO - 8, p.SEQ_MODULO - 1))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ops, min_size=5, max_size=60), st.integers(0, 40), seqs, seqs)
def test_hostile_stream_matches_the_model(
    stream: list[Op], chunk: int, host_seq: int, tel_seq: int
) -> None:
    harness = ClientHarness(host_seq, tel_seq)
    harness.apply(("request", "none", 0, 0, b""))  # something is outstanding from the start
    for op in stream:
        harness.apply(op, chunk)
    harness.check()


def test_the_model_sees_timeouts_end_in_a_lost_link_and_a_reconnect() -> None:
    # The fuzzer must reach the paths it claims to check: three unanswered tries lose the link.
    harness = ClientHarness()
    harness.apply(("request", "none", 0, 0, b""))
    pending = harness.model.pending
    assert pending is not None and pending.request is not None
    request = pending.request
    for _ in range(3):
        harness.apply(("timeout", "none", 0, 0, b""))
    assert harness.engine.state is LinkState.DISCONNECTED
    assert "stopped answering" in harness.engine.state_message
    assert type(request.future.exception(timeout=0)).__name__ == "NoAnswer"
    harness.apply(("tel", "none", 1, 0, b""))  # reconnects first, through the handshake
    e = harness.expected
    assert (e.timeouts, e.retries, e.lost_by_timeout, e.connects) == (3, 2, 1, 2)
    harness.check()


def sent_request(harness: ClientHarness, kind: str, *fields: str) -> tuple[Request, int]:
    engine = harness.engine
    assert engine.connected_generation is not None
    request = Request(kind, fields, generation=engine.connected_generation)
    carry_out(engine.submit(request))
    [frame] = frames_written(carry_out(engine.poll(harness.now)))
    return request, frame.seq


def test_answer_naming_another_kind_is_stale_and_the_real_answer_still_completes() -> None:
    harness = ClientHarness()
    engine = harness.engine
    request, seq = sent_request(harness, "INF", "120.0")
    carry_out(engine.feed(p.encode(p.Frame(seq, p.Kind.OK, ("VAC", "-60.0"))), harness.now))
    assert engine.stats.stale_frames == 1
    assert not request.future.done()  # a frame that is not its answer must not end it
    real = p.Frame(seq, p.Kind.OK, ("INF", "120.0"))
    carry_out(engine.feed(p.encode(real), harness.now))
    assert request.future.result(timeout=0) == real
    assert engine.state is LinkState.CONNECTED


def _tel(seq: int, ms: int) -> bytes:
    return p.encode(p.Telemetry(seq, ms, 1.0, 0.0, p.Status(0), p.Fault(0)).to_frame())


def test_one_replayed_old_telemetry_frame_is_stale_not_a_reboot() -> None:
    harness = ClientHarness()
    engine = harness.engine
    request, _seq = sent_request(harness, "HB")
    for seq in range(1, 300):  # three seconds of telemetry
        engine.feed(_tel(seq, 10 * seq), 0.0)
    engine.feed(_tel(5, 50), 0.0)  # a frame from 2.9 s ago, again
    assert engine.state is LinkState.CONNECTED and not request.future.done()
    assert engine.stats.stale_frames == 1
    engine.feed(_tel(300, 3000), 0.0)
    engine.feed(_tel(6, 60), 0.0)  # replays do not add up across fresh frames
    assert engine.state is LinkState.CONNECTED and engine.stats.telemetry_frames == 300


def test_a_rebooted_board_is_detected_on_its_second_frame() -> None:
    harness = ClientHarness()
    engine = harness.engine
    for seq in range(1, 300):
        engine.feed(_tel(seq, 10 * seq), 0.0)
    engine.feed(_tel(0, 3), 0.0)  # the board's clock restarts from zero
    assert engine.state is LinkState.CONNECTED
    engine.feed(_tel(1, 13), 0.0)
    assert engine.state is LinkState.DISCONNECTED and "restarted" in engine.state_message
    assert engine.stats.restarts == 1


class HostilePeer:
    """Plays the board on the master side of a pty: answers every request, streams TEL at
    100 Hz, and on the first INF throws replayed, duplicated, stale and damaged frames at the
    host before the real answer, so they all arrive while that request is outstanding."""

    def __init__(self) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.decoder = p.FrameDecoder()
        self.tel_lines: list[bytes] = []
        self.tel_seq = 0
        self.injected_stale = 0
        self.injected_damaged = 0
        self.injected = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="hostile-peer", daemon=True)

    def __enter__(self) -> HostilePeer:
        self._thread.start()
        return self

    def __exit__(self, *_exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        os.close(self.master)
        os.close(self.slave)

    def _run(self) -> None:
        next_tel = time.monotonic()
        while not self._stop.is_set():
            ready, _, _ = select.select([self.master], [], [], 0.005)
            if ready:
                for frame in self.decoder.feed(os.read(self.master, 4096)):
                    os.write(self.master, self._answer(frame))
            if time.monotonic() >= next_tel:
                next_tel += 0.01
                tel = p.Telemetry(
                    self.tel_seq,
                    int(time.monotonic() * 1000),
                    1.0,
                    0.0,
                    p.Status.VENTED,
                    p.Fault(0),
                )
                self.tel_seq += 1
                line = p.encode(tel.to_frame())
                self.tel_lines.append(line)
                os.write(self.master, line)

    def _answer(self, frame: p.Frame) -> bytes:
        fields: tuple[str, ...] = (frame.kind, *frame.fields)
        if frame.kind == "ID":
            fields = p.Identity("octoboard-peer", "0", "1", frozenset({"INF", "VAC"})).to_fields()
        elif frame.kind == "CLR":
            fields = ("CLR", "00")
        answer = p.encode(p.Frame(frame.seq, p.Kind.OK, fields))
        if frame.kind != "INF" or self.injected.is_set():
            return answer
        return self._hostile(frame.seq, answer) + answer

    def _hostile(self, seq: int, answer: bytes) -> bytes:
        replays = self.tel_lines[-6:-1] + self.tel_lines[-1:] * 2  # older TEL, the last twice
        stale = [
            p.encode(p.Frame((seq - 1) % p.SEQ_MODULO, p.Kind.OK, ("INF", "120.0"))),
            p.encode(p.Frame((seq - 2) % p.SEQ_MODULO, p.Kind.ERROR, ("RANGE", "late"))),
            p.encode(p.Frame((seq + 7) % p.SEQ_MODULO, p.Kind.OK, ("INF", "120.0"))),
            p.encode(p.Frame(seq, p.Kind.OK, ("VAC", "-60.0"))),  # its seq, another kind
        ]
        flipped = bytearray(answer)
        flipped[len(flipped) // 2] ^= 0x04  # as the sim board's corrupt_every does
        damaged = [bytes(flipped), answer[:7], b"\x00\xffnoise\n"]  # the cut one ends at '$'
        self.injected_stale = len(replays) + len(stale)
        self.injected_damaged = 2
        self.injected.set()
        return b"".join(replays + stale + damaged)


def test_hostile_peer_over_a_pty_cannot_answer_for_the_board_or_replay_telemetry() -> None:
    delivered: list[p.Telemetry] = []
    with HostilePeer() as peer:
        client = serial_client(
            peer.path,
            on_telemetry=lambda tel, _t: delivered.append(tel),
            ack_timeout_s=1.0,  # long: no natural late answers
        )
        client.start()
        try:
            assert client.wait_connected(3.0)
            wait_until(lambda: len(delivered) >= 10, 2.0, "telemetry")
            stale, rejected = client.stats.stale_frames, client.decoder_stats.rejected
            assert client.set_inflation(120.0).result(3.0) == 120.0  # by its own answer only
            assert peer.injected.is_set()
            assert client.stats.stale_frames - stale == peer.injected_stale
            assert client.decoder_stats.rejected - rejected == peer.injected_damaged
            wait_until(lambda: delivered[-1].seq > peer.tel_seq - 3, 2.0, "telemetry after")
            assert client.state is LinkState.CONNECTED and client.stats.connects == 1
            assert client.stats.timeouts == 0
        finally:
            client.stop()
    seqs = [tel.seq for tel in delivered]
    assert seqs == sorted(set(seqs)), "a replayed or duplicated TEL reached the callback"
