"""Hostile bytes for a board's decoder (docs/PROTOCOL.md section 11), and what must come of them.

A corpus is a list of pieces: clean requests, the same with one bit flipped, cut short, spliced
by a new '$', over-long lines, noise, and frames whose checksum is right but whose syntax is
not (seq 65536, a lower-case kind, a tab in a field), plus legal variants (CR LF, lower-case
hex, leading zeros in seq). Which frames a board must answer is decided by the Python decoder
fed the same bytes one at a time; the firmware's decoder and board are held to that.

Every request in it is harmless (HB, CLR, ID, VENT, zero setpoints, unknown kinds, wrong
arity), so the answers do not depend on the board's state.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from octogripper_ros.link import wire as p

HARMLESS = (
    ("HB", ()),
    ("CLR", ()),
    ("ID", ()),
    ("VENT", ()),
    ("INF", ("0.0",)),
    ("VAC", ("0.0",)),
    ("RATE", ("100",)),
    ("NOPE", ()),  # UNKNOWN
    ("TEL", ()),  # UNKNOWN: boards do not take telemetry
    ("HB", ("1",)),  # ARGS: wrong arity
    ("INF", ("abc",)),  # ARGS: not a number
    ("INF", ("nan",)),  # ARGS: not finite
    ("RATE", ("1_00",)),  # a number to Python's float() and to the firmware alike
)


# Fields at the edges, for both boards' answers: rounding ties of "%.1f" and "%g", each limit
# and a hair past it, the ends of a 32-bit float's range, digits a float cannot hold, the
# syntax's corners.
FIELD_EDGES = (
    "0.25", "0.35", "0.45", "-0.04", "-0.05", "250.05", "0.1000005", "3.14159265358979",
    "300", "300.00001", "300.0001", "-80.00001", "-80.0001", "2000.0001", "49.99999", "50",
    "10000.001", "5000.0001", "120.00001", "999999.5", "16777217", "1e-39", "-1e-39", "-0",
    "1.1754943e-38", "3.4028235e38", "3.40282357e38", "-3.4028235e38", "1.2345678901234567891",
    "0" * 30 + "1", "1" + "0" * 30, "1e99999", " 5 ", "1_0", "+.5", "5.", "", "1e", "1__0",
)  # fmt: skip


@dataclass(frozen=True)
class Piece:
    data: bytes
    kind: str  # what was done to it, for failure messages


def _with_crc(body: bytes, lower: bool = False, crlf: bool = False) -> bytes:
    crc = f"{p.crc16(body):04X}"
    crc = crc.lower() if lower else crc
    return b"$" + body + b"*" + crc.encode() + (b"\r\n" if crlf else b"\n")


def _request(rng: random.Random, seq: int) -> tuple[str, bytes]:
    kind, fields = rng.choice(HARMLESS)
    return kind, ",".join((str(seq), kind, *fields)).encode()


def corpus(rng: random.Random, pieces: int, first_seq: int = 1) -> list[Piece]:
    """Pieces with distinct seqs from first_seq on (a flip never yields a valid frame: CRC-16
    catches every single-bit error)."""
    out: list[Piece] = []
    seq = first_seq
    for _ in range(pieces):
        seq += 1
        kind, body = _request(rng, seq)
        clean = _with_crc(body)
        roll = rng.random()
        if roll < 0.25:
            out.append(Piece(clean, f"clean {kind}"))
        elif roll < 0.45:
            damaged = bytearray(clean)
            bit = rng.randrange(8 * (len(clean) - 1))  # any bit but the LF's
            damaged[bit // 8] ^= 1 << (bit % 8)
            out.append(Piece(bytes(damaged) + b"\n", f"flip bit {bit} of {kind}"))
        elif roll < 0.55:
            out.append(Piece(clean[: rng.randrange(1, len(clean) - 1)], f"cut {kind}"))
        elif roll < 0.62:
            noise = bytes(rng.choice(b"\x00\xff\r\n*,abc123") for _ in range(rng.randrange(1, 40)))
            out.append(Piece(noise, "noise"))
        elif roll < 0.67:
            filler = bytes(rng.choice(b"ABCxyz019,.*") for _ in range(rng.randrange(119, 200)))
            out.append(Piece(b"$" + filler + rng.choice((b"\n", b"")), "over-long line"))
        elif roll < 0.77:
            variant = rng.choice(("crlf", "lower", "zeros"))
            if variant == "zeros":
                out.append(Piece(_with_crc(b"00" + body), f"leading zeros {kind}"))
            else:
                out.append(Piece(_with_crc(body, variant == "lower", variant == "crlf"), variant))
        else:
            bad = rng.choice(
                (
                    b"65536,HB",
                    f"{seq},hb".encode(),
                    f"{seq},HB,a\tb".encode(),
                    f"{seq},HB,\x7f".encode(),
                    f"{seq},,HB".encode(),
                    f"{seq}HB".encode(),
                    f"{seq},H B".encode(),
                    f"{seq},HB,\xc3\xa9".encode("latin-1"),
                    f"{seq},HB,a*b".encode(),
                )
            )
            out.append(Piece(_with_crc(bad), f"good CRC, bad syntax {bad!r}"))
    return out


def reference_decode(data: bytes) -> tuple[list[p.Frame], p.DecoderStats]:
    """The Python decoder, fed one byte at a time (the firmware's decoder works that way)."""
    decoder = p.FrameDecoder()
    frames: list[p.Frame] = []
    for i in range(len(data)):
        frames += decoder.feed(data[i : i + 1])
    return frames, decoder.stats
