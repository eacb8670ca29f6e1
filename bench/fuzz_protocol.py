"""Fuzz the frame decoder and the link engine with a million hostile cases.

    python bench/fuzz_protocol.py [--cases 1000000] [--seed 1] [--decoder-share 0.3]

Two kinds of case, drawn from one seeded generator (the same seed gives the same run):

- client: one operation of test/fuzz_harness.py (a late, future, mismatched or own answer, a
  fresh, replayed, duplicated, broken or rebooted TEL, one flipped bit, a cut frame, noise, a
  request, a request from an earlier connection, time up to the next timeout) driven through
  the LinkEngine's public API (submit, poll, feed in random chunks, an injected clock), in
  streams of up to 80 operations per fresh engine. Three unanswered tries lose the link and the
  harness reconnects through the engine's own handshake. After every case the engine must agree
  exactly with the protocol model: counters (frames, rejections, stale, telemetry, drops,
  timeouts, retries, completions, restarts, connects), telemetry handed on (strictly advancing),
  what it wrote, which request completed with which frame or error, link state.
- decoder: a few valid frames, then 1-4 rough mutations (bit flips anywhere, inserted noise,
  '$' or LF, deleted or duplicated spans) fed to a fresh FrameDecoder in random chunks. Every
  frame it yields must appear in the stream with a checksum that an independent CRC-16/CCITT-
  FALSE (the table-driven C routine of PROTOCOL.md section 3) confirms; its buffer stays within
  MAX_FRAME_LEN; frames_ok equals what it yielded. Frames that pass although nobody sent them
  (a mutation that happens to produce a good CRC) are legal by the protocol and only counted.

Prints cases/s, the totals and the rejections by kind; exits 1 at the first broken invariant,
printing the RNG seed and the case that broke it.
"""

from __future__ import annotations

import argparse
import random
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "test")]

from fuzz_harness import MUTATIONS, NAMES, ClientHarness, Op  # noqa: E402

from octogripper_ros.link import wire as p  # noqa: E402

STREAM_MAX = 80
NEVER_SENT = "decoder: accepted though never sent (good CRC by chance)"
KINDS = [k.value for k in p.Kind]
FIELD_CHARS = [chr(c) for c in range(0x20, 0x7F) if chr(c) not in "$*,"]


def _crc_table() -> list[int]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
        table.append(crc & 0xFFFF)
    return table


CRC_TABLE = _crc_table()


def crc16_reference(data: bytes) -> int:
    """CRC-16/CCITT-FALSE written out, not binascii: an independent check of the decoder."""
    crc = 0xFFFF
    for byte in data:
        crc = ((crc << 8) & 0xFFFF) ^ CRC_TABLE[((crc >> 8) ^ byte) & 0xFF]
    return crc


def in_stream_with_good_crc(data: bytes, body: bytes) -> bool:
    """Is '$body*XXXX' somewhere in the stream with XXXX the body's true CRC?"""
    want = crc16_reference(body)
    at = data.find(b"$" + body + b"*")
    while at >= 0:
        text = data[at + len(body) + 2 : at + len(body) + 6]
        hex_ok = len(text) == 4 and all(c in b"0123456789ABCDEFabcdef" for c in text)
        if hex_ok and int(text, 16) == want:
            return True
        at = data.find(b"$" + body + b"*", at + 1)
    return False


def random_op(rng: random.Random) -> Op:
    name = rng.choice(NAMES)
    mutation = rng.choice(MUTATIONS) if rng.random() < 0.5 else "none"
    garbage = rng.randbytes(rng.randrange(24)) if name == "garbage" else b""
    return (name, mutation, rng.randrange(1 << 16), rng.randrange(1 << 16), garbage)


def random_frame(rng: random.Random) -> p.Frame:
    fields = tuple(
        "".join(rng.choices(FIELD_CHARS, k=rng.randrange(8))) for _ in range(rng.randrange(5))
    )
    return p.Frame(rng.randrange(p.SEQ_MODULO), rng.choice(KINDS), fields)


def mutate(rng: random.Random, data: bytearray) -> None:
    how = rng.randrange(6)
    if not data:
        data += rng.randbytes(4)
        return
    at = rng.randrange(len(data))
    if how == 0:
        data[at] ^= 1 << rng.randrange(8)
    elif how == 1:
        data[at:at] = rng.randbytes(rng.randrange(1, 12))
    elif how == 2:
        data[at:at] = rng.choice((b"$", b"\n", b"\r\n", b"*"))
    elif how == 3:
        del data[at : at + rng.randrange(1, 20)]
    elif how == 4:
        end = min(len(data), at + rng.randrange(1, 60))
        data[at:at] = data[at:end]  # a duplicated span: replays, stutters
    else:
        data[at] = rng.randrange(256)


def decoder_case(rng: random.Random, totals: Counter[str]) -> None:
    sent = [random_frame(rng) for _ in range(rng.randrange(1, 6))]
    stream = bytearray(b"".join(p.encode(f) for f in sent))
    for _ in range(rng.randrange(1, 5)):
        mutate(rng, stream)
    data = bytes(stream)
    decoder = p.FrameDecoder()
    out: list[p.Frame] = []
    i = 0
    while i < len(data):
        step = rng.randrange(1, 64)
        out += decoder.feed(data[i : i + step])
        i += step
        assert decoder.pending_bytes <= p.MAX_FRAME_LEN, "decoder buffer grows"
    stats = decoder.stats
    assert stats.frames_ok == len(out), "frames_ok does not count what was yielded"
    for frame in out:
        body = p.encode(frame)[1:-6]  # raises if the decoder yielded something unencodable
        assert in_stream_with_good_crc(data, body), f"yielded {frame}: no such line, good CRC"
        if frame not in sent:
            totals[NEVER_SENT] += 1
    totals["decoder: frames yielded"] += len(out)
    totals["decoder: rejected_checksum"] += stats.rejected_checksum
    totals["decoder: rejected_malformed"] += stats.rejected_malformed
    totals["decoder: bytes_skipped"] += stats.bytes_skipped


def client_totals(harness: ClientHarness, totals: Counter[str]) -> None:
    engine, e = harness.engine, harness.expected
    dec, st = engine.decoder.stats, engine.stats
    totals["client: rejected_checksum"] += dec.rejected_checksum
    totals["client: rejected_malformed (decoder + broken TEL fields)"] += dec.rejected_malformed
    totals["client: stale_frames (late/future/mismatched answers, replayed TEL)"] += st.stale_frames
    totals["client: telemetry accepted"] += st.telemetry_frames
    totals["client: telemetry drops counted"] += st.telemetry_dropped
    totals["client: requests completed by their own answer (handshakes included)"] += st.completed
    totals["client: timeouts / resends"] += st.timeouts
    totals["client: links lost to 3 unanswered tries"] += e.lost_by_timeout
    totals["client: reboots detected (re-identify)"] += st.restarts
    totals["client: reconnects through the handshake"] += st.connects - 1
    totals["client: requests from an earlier connection refused"] += e.stale_requests
    totals["client: heartbeats sent when idle"] += e.heartbeats
    totals["client: damaged frames sent"] += e.damaged_sent
    totals["client: damaged but identical (CRC hex case)"] += e.damaged_identical


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=1_000_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--decoder-share", type=float, default=0.3)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    totals: Counter[str] = Counter()
    totals[NEVER_SENT] = 0  # printed even when it stays 0
    start = time.perf_counter()
    done = 0
    harness: ClientHarness | None = None
    stream: list[Op] = []
    left = 0
    try:
        while done < args.cases:
            if rng.random() < args.decoder_share:
                decoder_case(rng, totals)
                totals["cases: decoder"] += 1
            else:
                if left == 0:
                    if harness is not None:
                        client_totals(harness, totals)
                    harness = ClientHarness(rng.randrange(p.SEQ_MODULO), rng.randrange(1 << 16))
                    stream, left = [], rng.randrange(1, STREAM_MAX + 1)
                    harness.apply(("request", "none", 0, 0, b""))
                assert harness is not None  # made when the first stream starts
                op = random_op(rng)
                stream.append(op)
                harness.apply(op, rng.randrange(0, 40))
                left -= 1
                totals["cases: client"] += 1
            done += 1
            if done % 100_000 == 0:
                rate = done / (time.perf_counter() - start)
                print(f"  {done:>9,} cases  {rate:,.0f}/s", flush=True)
    except Exception:
        traceback.print_exc()
        print(f"INVARIANT BROKEN at case {done:,} (seed {args.seed})", file=sys.stderr)
        if stream:
            print(f"client stream so far: {stream}", file=sys.stderr)
        return 1
    if harness is not None:
        client_totals(harness, totals)
    elapsed = time.perf_counter() - start
    print(f"{done:,} cases in {elapsed:.1f} s: {done / elapsed:,.0f} cases/s (seed {args.seed})")
    for key, value in sorted(totals.items()):
        print(f"  {key:<70} {value:>12,}")
    print("all invariants held")
    return 0


if __name__ == "__main__":
    sys.exit(main())
