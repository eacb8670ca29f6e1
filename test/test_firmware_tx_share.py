"""How the firmware shares its 256-byte TX ring between answers and telemetry (tx_share.c, the
host build): nothing ever waits for room, an answer that does not fit is dropped and counted,
the telemetry keeps its rate under a flood, and the answer to a host that waits for it always
fits, even with the line full of TEL at RATE 2000.

The ring is modelled millisecond by millisecond as main.c drives it: requests arrive at the
line's rate and each answer asks tx_share_answer; once a millisecond the control cycle offers
a due TEL to tx_share_telemetry; the UART drains the line's rate. The real firmware under a
flood is test_board_conformance's; this holds the rule itself to its figures."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

from firmware_core import library

LIB = library()
LIB.tx_share_answer.argtypes = [
    ctypes.c_void_p,
    ctypes.c_uint16,
    ctypes.c_uint8,
    ctypes.c_bool,
    ctypes.c_bool,
]
LIB.tx_share_answer.restype = ctypes.c_bool
LIB.tx_share_telemetry.argtypes = [ctypes.c_void_p, ctypes.c_uint16]
LIB.tx_share_telemetry.restype = ctypes.c_bool

RING = 255  # bytes free in an empty 256-byte ring (one slot tells full from empty)
LINE_BYTES_PER_MS = 11.52  # 115200 baud 8N1
TEL_LEN = 33  # $123,TEL,45678,100.0,-0.1,09,00*XXXX


class TxShare(ctypes.Structure):
    _fields_ = [("answers_dropped", ctypes.c_uint32), ("flooded", ctypes.c_bool)]


@dataclass
class Run:
    answers_sent: int = 0
    answers_dropped: int = 0  # as the model saw them
    counted: int = 0  # as the firmware counted them
    tels_sent: int = 0
    tels_due: int = 0
    bytes_sent: float = 0.0


def run(
    ms: int, rate_hz: float, answer_len: int, requests_per_ms: float, one_at_a_time: bool = False
) -> Run:
    """`requests_per_ms` requests arrive each ms (a fraction accumulates); one_at_a_time: the
    next request only once the last answer has left the ring, as the driver does."""
    share, out = TxShare(), Run()
    room, owed, arrivals, due_at = float(RING), 0.0, 0.0, 0.0
    period = 1000.0 / rate_hz
    waiting_for = 0.0  # bytes still ahead of the last answer in the ring
    for now in range(ms):
        drained = min(LINE_BYTES_PER_MS, RING - room)
        room += drained
        out.bytes_sent += drained
        waiting_for = max(0.0, waiting_for - drained)
        arrivals += requests_per_ms
        while arrivals >= 1.0 and not (one_at_a_time and waiting_for > 0):
            arrivals -= 1.0
            queued = waiting_for > 0
            if LIB.tx_share_answer(ctypes.byref(share), int(room), answer_len, owed > 0, queued):
                room -= answer_len
                waiting_for = RING - room
                out.answers_sent += 1
            else:
                out.answers_dropped += 1
        while now >= due_at:  # main.c: the TEL schedule catches up at most one period
            owed = min(owed + 1, 2)
            out.tels_due += 1
            due_at += period
        if owed and LIB.tx_share_telemetry(ctypes.byref(share), int(room)):
            room -= TEL_LEN
            owed -= 1
            out.tels_sent += 1
    out.counted = share.answers_dropped
    return out


def test_a_flood_of_heartbeats_drops_answers_counts_each_and_keeps_the_telemetry() -> None:
    # "$1234,HB*XXXX\n" is 14 bytes, its answer "$1234,OK,HB*XXXX\n" 17: more than the line.
    flood = run(2000, 100.0, 17, LINE_BYTES_PER_MS / 14)
    assert flood.answers_dropped > 0 and flood.counted == flood.answers_dropped
    assert flood.tels_sent >= 0.98 * flood.tels_due  # 100 Hz kept
    assert flood.answers_sent * 17 + flood.tels_sent * TEL_LEN > 0.97 * 2000 * LINE_BYTES_PER_MS


def test_at_rate_2000_the_answer_to_a_waiting_host_always_fits() -> None:
    # The longest answer: "$65535,ERR,UNKNOWN," + 60 characters of text + "*XXXX\n".
    full = run(2000, 2000.0, 85, 0.05, one_at_a_time=True)
    assert full.answers_dropped == 0 and full.answers_sent == 100
    assert full.bytes_sent > 0.97 * 2000 * LINE_BYTES_PER_MS  # and the TELs fill the line


def test_a_flood_at_rate_2000_still_lets_answers_through() -> None:
    # Both ask for more than the line: the telemetry takes most of it, answers get a turn
    # after each TEL that finds room for one.
    both = run(2000, 2000.0, 17, LINE_BYTES_PER_MS / 14)
    assert both.counted == both.answers_dropped
    assert both.answers_sent > 0.05 * both.tels_sent
    assert both.bytes_sent > 0.97 * 2000 * LINE_BYTES_PER_MS


def test_without_a_flood_nothing_is_dropped() -> None:
    quiet = run(2000, 100.0, 17, 0.02, one_at_a_time=True)  # a heartbeat every 50 ms
    assert quiet.answers_dropped == quiet.counted == 0 and quiet.tels_sent == quiet.tels_due


def test_an_answer_that_just_fits_is_sent_and_one_byte_more_is_dropped() -> None:
    share = TxShare()
    assert LIB.tx_share_answer(ctypes.byref(share), 17, 17, True, False)  # not flooded: no reserve
    assert not LIB.tx_share_answer(ctypes.byref(share), 16, 17, False, False)
    assert share.answers_dropped == 1 and not share.flooded
    # A second answer while the first is still queued: flooded, a due TEL's room is kept.
    assert not LIB.tx_share_answer(ctypes.byref(share), 17 + 47, 17, True, True)
    assert share.flooded and LIB.tx_share_answer(ctypes.byref(share), 17 + 48, 17, True, True)
    assert not LIB.tx_share_telemetry(ctypes.byref(share), 47)
    assert LIB.tx_share_telemetry(ctypes.byref(share), 48) and not share.flooded
    assert not LIB.tx_share_telemetry(ctypes.byref(share), 48 + 119)  # room for an answer again
    assert LIB.tx_share_telemetry(ctypes.byref(share), 48 + 120)


def test_a_contact_frame_leaves_room_for_an_answer_as_a_tel_does() -> None:
    LIB.tx_share_contact.argtypes = [ctypes.c_void_p, ctypes.c_uint16, ctypes.c_uint8]
    LIB.tx_share_contact.restype = ctypes.c_bool
    share = TxShare()
    assert not LIB.tx_share_contact(ctypes.byref(share), 53 + 119, 53)  # PROTOCOL.md section 15
    assert LIB.tx_share_contact(ctypes.byref(share), 53 + 120, 53)
    share.flooded = True  # answers crowd the ring: it takes the next room, as a due TEL
    assert not LIB.tx_share_contact(ctypes.byref(share), 52, 53)
    assert LIB.tx_share_contact(ctypes.byref(share), 53, 53) and share.flooded  # it is no TEL
