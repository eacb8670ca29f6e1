"""Wire format: round trips, the documented examples, and a decoder that survives anything."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from octogripper_ros.link import wire as p

field_text = st.text(
    alphabet=st.characters(min_codepoint=0x20, max_codepoint=0x7E, exclude_characters="$*,"),
    max_size=12,
)
frames = st.builds(
    p.Frame,
    seq=st.integers(0, p.SEQ_MODULO - 1),
    kind=st.sampled_from([k.value for k in p.Kind]),
    fields=st.lists(field_text, max_size=5).map(tuple),
)


def test_documented_example_encodes_byte_for_byte() -> None:
    # The example in docs/PROTOCOL.md: set inflation to 250 kPa as request 7.
    assert p.encode(p.Frame(7, "INF", ("250.0",))) == b"$7,INF,250.0*%04X\n" % p.crc16(
        b"7,INF,250.0"
    )
    assert p.crc16(b"123456789") == 0x29B1  # CRC-16/CCITT-FALSE check value


@given(frames)
def test_round_trip(frame: p.Frame) -> None:
    assert p.FrameDecoder().feed(p.encode(frame)) == [frame]


@given(frames, st.integers(1, 20))
def test_round_trip_in_arbitrary_chunks(frame: p.Frame, chunk: int) -> None:
    data = p.encode(frame) * 3
    decoder = p.FrameDecoder()
    out = []
    for i in range(0, len(data), chunk):
        out += decoder.feed(data[i : i + chunk])
    assert out == [frame] * 3


def test_carriage_return_before_newline_is_accepted() -> None:
    line = p.encode(p.Frame(1, "HB"))
    assert p.parse_line(line[:-1] + b"\r\n") == p.Frame(1, "HB")


def test_bad_checksum_is_rejected_and_counted() -> None:
    line = bytearray(p.encode(p.Frame(3, "VAC", ("-80.0",))))
    line[5] ^= 0x01
    decoder = p.FrameDecoder()
    assert decoder.feed(bytes(line)) == []
    assert decoder.stats.rejected_checksum == 1


def test_resyncs_after_garbage_and_partial_frame() -> None:
    good = p.encode(p.Frame(9, "HB"))
    decoder = p.FrameDecoder()
    out = decoder.feed(b"\x00\xffnoise" + good[:6] + good + b"junk\n" + good)
    assert out == [p.Frame(9, "HB")] * 2
    assert decoder.stats.rejected_malformed == 1  # the frame cut short by a new '$'
    assert decoder.stats.bytes_skipped > 0


def test_overlong_frame_is_dropped_without_growing_the_buffer() -> None:
    decoder = p.FrameDecoder()
    assert decoder.feed(b"$" + b"A" * 500) == []
    assert decoder.stats.rejected_malformed >= 1
    assert decoder.pending_bytes <= p.MAX_FRAME_LEN
    assert decoder.feed(p.encode(p.Frame(1, "HB"))) == [p.Frame(1, "HB")]


def test_frame_rejects_reserved_characters() -> None:
    with pytest.raises(p.ProtocolError):
        p.Frame(1, "INF", ("1,2",))
    with pytest.raises(p.ProtocolError):
        p.Frame(1, "inf")
    with pytest.raises(p.ProtocolError):
        p.Frame(70000, "HB")


@settings(max_examples=300)
@given(st.binary(max_size=400))
def test_random_bytes_never_crash_and_never_yield_a_bad_frame(data: bytes) -> None:
    for frame in p.FrameDecoder().feed(data):
        assert p.parse_line(p.encode(frame)) == frame  # every frame out re-encodes cleanly


@settings(max_examples=300)
@given(st.lists(frames, min_size=1, max_size=5), st.data())
def test_bit_flips_and_truncations_never_yield_a_frame_with_a_failing_checksum(
    sent: list[p.Frame], data: st.DataObject
) -> None:
    stream = bytearray(b"".join(p.encode(f) for f in sent))
    flips = data.draw(st.lists(st.integers(0, len(stream) * 8 - 1), max_size=4))
    for bit in flips:
        stream[bit // 8] ^= 1 << (bit % 8)
    cut = data.draw(st.integers(0, len(stream)))
    decoder = p.FrameDecoder()
    received = decoder.feed(bytes(stream[:cut]))
    for frame in received:
        # Whatever came out carries a checksum that matches its body; flipped frames are counted.
        assert p.parse_line(p.encode(frame)) == frame
    assert decoder.stats.frames_ok == len(received)


def test_telemetry_round_trip_with_a_missing_line() -> None:
    tel = p.Telemetry(5, 1234, 250.0, None, p.Status.INFLATING, p.Fault.DWELL)
    assert p.Telemetry.from_frame(p.parse_line(p.encode(tel.to_frame()))) == tel


@pytest.mark.parametrize(
    "fields",
    [
        ("12", "1.0", "2.0", "00"),
        ("x", "1.0", "2.0", "00", "00"),
        ("1", "nan", "", "00", "00"),
        ("1", "1.0", "2.0", "zz", "00"),
    ],
)
def test_malformed_telemetry_is_refused(fields: tuple[str, ...]) -> None:
    with pytest.raises(p.ProtocolError):
        p.Telemetry.from_frame(p.Frame(1, "TEL", fields))


def test_identity_round_trip_and_flag_names() -> None:
    ident = p.Identity("octoboard-sim", "1.0.0", "1", frozenset({"INF"}))
    assert p.Identity.from_fields(ident.to_fields()) == ident
    assert p.flag_names(p.Fault.WATCHDOG | p.Fault.DWELL) == "WATCHDOG+DWELL"
    assert p.flag_names(p.Fault(0)) == "none"


def test_sequence_distance_wraps() -> None:
    assert p.seq_distance(2, p.SEQ_MODULO - 1) == 3
    assert p.next_seq(p.SEQ_MODULO - 1) == 0
