"""Numbers on the wire as both boards take and print them (docs/PROTOCOL.md section 5): the
firmware's number.c (host build) against the simulated board's sim/float32.py, and both against
the exact value of the decimal: every field is rounded once to the nearest 32-bit float (ties to
even), and "%.1f" / "%g" print that float's exact value rounded as printf rounds it."""

from __future__ import annotations

import ctypes
import math
import struct
from fractions import Fraction

import pytest
from firmware_core import library
from hypothesis import example, given, settings
from hypothesis import strategies as st

from octogripper_ros.sim import float32

LIB = library()
LIB.parse_number.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_float)]
LIB.parse_number.restype = ctypes.c_int
for _name in ("format_g", "format_tenths"):
    getattr(LIB, _name).argtypes = [ctypes.c_char_p, ctypes.c_float]
STATUS = {1: float32.Refused.SYNTAX, 2: float32.Refused.TOO_LARGE, 3: float32.Refused.TOO_PRECISE}
FLT_MAX = struct.unpack("<f", b"\xff\xff\x7f\x7f")[0]


def c_parse(text: str) -> float | float32.Refused:
    out = ctypes.c_float()
    status = LIB.parse_number(text.encode(), ctypes.byref(out))
    return out.value if status == 0 else STATUS[status]


def py_parse(text: str) -> float | float32.Refused:
    try:
        return float32.parse(text)
    except float32.NumberError as exc:
        return exc.why


def bits(value: float | float32.Refused) -> object:
    """A value by its float32 bits (so -0.0 and 0.0 differ), a refusal as itself."""
    return value if isinstance(value, float32.Refused) else struct.pack("<f", value)


def c_format(name: str, value: float) -> str:
    out = ctypes.create_string_buffer(32)
    getattr(LIB, name)(out, value)
    return out.value.decode()


def neighbours(value: float) -> tuple[float, float]:
    """The float32 values just below and just above a positive float32."""
    (raw,) = struct.unpack("<I", struct.pack("<f", value))
    below, above = (struct.unpack("<f", struct.pack("<I", raw + d))[0] for d in (-1, 1))
    return below, above


def decimal_text(digits: str, exp10: int, sign: str) -> str:
    mantissa = f"{digits[:1]}.{digits[1:]}" if len(digits) > 1 else digits
    return f"{sign}{mantissa}e{exp10}"


decimals = st.builds(
    decimal_text,
    st.text("0123456789", min_size=1, max_size=21),
    st.integers(-50, 45),
    st.sampled_from(["", "-", "+"]),
)
float32s = st.floats(width=32, allow_nan=False, allow_infinity=False)
shapes = st.one_of(
    decimals,
    float32s.map(repr),
    float32s.map(lambda v: f"{v:.9g}"),
    float32s.map(lambda v: f"{v:.1f}"),
    float32s.map(lambda v: f"{v:g}"),
    st.text(" 0123456789.-+eE_x", max_size=24),
)


@settings(max_examples=3000, deadline=None)
@given(shapes)
@example("3.4028235e38")  # FLT_MAX once the double is rounded: RANGE, never ARGS
@example("3.40282357e38")  # past FLT_MAX by more than half an ulp: too large
@example("1.1754943e-38")  # just below the smallest normal float: rounds up to it
@example("16777217")  # 2^24 + 1: a tie, to even
@example("0.1000005")
@example("1" + "0" * 40 + "e-40")  # 41 digits, one of them significant
@example("1_0.5e0_1")
def test_both_boards_read_every_field_alike(text: str) -> None:
    assert bits(c_parse(text)) == bits(py_parse(text)), text


@settings(max_examples=2000, deadline=None)
@given(decimals)
@example("16777217")
@example("16777219")
@example("-33554434")
def test_a_field_is_the_nearest_float32_ties_to_even(text: str) -> None:
    value = py_parse(text)
    if value == float32.Refused.TOO_PRECISE:
        return
    exact = Fraction(text.replace("_", ""))
    if value == float32.Refused.TOO_LARGE:
        assert abs(exact) > Fraction(FLT_MAX)
        return
    assert isinstance(value, float)
    if abs(exact) < Fraction(2) ** -126:  # below the normal range: a zero of its sign
        assert value == 0.0
        return
    if value == 0.0:  # the smallest normal float is nearer than zero... unless it is not
        assert abs(exact) < Fraction(2) ** -126
        return
    magnitude = abs(Fraction(value))
    below, above = (Fraction(v) for v in neighbours(abs(value)))
    error = abs(abs(exact) - magnitude)
    assert error <= abs(abs(exact) - below) and error <= abs(abs(exact) - above), text
    tie = error in (abs(abs(exact) - below), abs(abs(exact) - above))
    if tie:
        (raw,) = struct.unpack("<I", struct.pack("<f", abs(value)))
        assert raw % 2 == 0, f"{text}: a tie goes to the even mantissa"
    assert (value < 0) == (exact < 0)


@settings(max_examples=3000, deadline=None)
@given(float32s)
@example(0.25)  # a tie: "%.1f" gives 0.2, as printf and Python do
@example(0.35)
@example(0.1000005)
@example(999999.5)  # rounds into a new digit: 1e+06
@example(-0.0)
@example(-0.04)
@example(FLT_MAX)
@example(1.1754943508222875e-38)
def test_both_boards_print_every_float32_alike(value: float) -> None:
    (value,) = struct.unpack("<f", struct.pack("<f", value))
    assert c_format("format_g", value) == float32.format_g(value)
    if abs(value) < 2**28:  # number.h: "%.1f" is exact below 2^28 (no pressure comes near)
        assert c_format("format_tenths", value) == float32.format_tenths(value)


@pytest.mark.parametrize(
    "text, why",
    [
        ("abc", float32.Refused.SYNTAX),
        ("", float32.Refused.SYNTAX),
        ("inf", float32.Refused.SYNTAX),
        ("nan", float32.Refused.SYNTAX),
        ("0x10", float32.Refused.SYNTAX),
        ("1__0", float32.Refused.SYNTAX),
        ("1e400", float32.Refused.TOO_LARGE),
        ("1.2345678901234567891", float32.Refused.TOO_PRECISE),
    ],
)
def test_a_field_a_32_bit_board_cannot_take_is_refused_with_its_reason(
    text: str, why: float32.Refused
) -> None:
    assert c_parse(text) == py_parse(text) == why
    assert math.isfinite(float32.parse("1.234567890123456789"))  # 19 digits are taken
