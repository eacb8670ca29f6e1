"""Numbers as a board that computes in 32-bit floats reads and prints them (docs/PROTOCOL.md
section 5): the simulated board's side of firmware/src/core/number.c, so both boards take every
field to the same value and print it with the same digits.

A field is a decimal number (optional sign, digits, fraction, exponent; surrounding spaces and
'_' between digits as Python's float() allows; no inf, nan or hex) of at most 19 significant
digits. Its exact value is rounded once to the nearest 32-bit float, ties to even (not through a
double first, which would round twice); a value beyond the largest float is refused, one below
the smallest normal float is a zero of its sign. Printed with "%.1f" or "%g", a float32 held in a
Python float gives the digits of its exact value, rounded as printf rounds them: as the C does.
"""

from __future__ import annotations

import math
import re
from enum import Enum
from fractions import Fraction

MAX_DIGITS = 19  # number.h NUMBER_MAX_DIGITS: a double's repr needs 17
_DIGITS = r"[0-9](?:_?[0-9])*"
_SYNTAX = re.compile(  # sign, whole digits, fraction digits, exponent
    rf" *([+-]?)((?:{_DIGITS})?)(?:\.((?:{_DIGITS})?))?(?:[eE]([+-]?{_DIGITS}))? *"
)
_MANTISSA_BITS = 24
_MIN_EXP2 = -149  # the exponent of m * 2^e of the smallest normal float: 2^23 * 2^-149
_MAX_EXP2 = 104  # of the largest: (2^24 - 1) * 2^104


class Refused(Enum):
    """Why a field is not a number a 32-bit board can take (number.h number_status_t)."""

    SYNTAX = "is not a decimal number"
    TOO_LARGE = "is too large for a 32-bit float"
    TOO_PRECISE = f"has over {MAX_DIGITS} significant digits"


class NumberError(ValueError):
    def __init__(self, text: str, why: Refused) -> None:
        super().__init__(f"value '{text}' {why.value}")
        self.why = why


def parse(text: str) -> float:
    """The field's value as the nearest 32-bit float (as a Python float, exactly)."""
    match = _SYNTAX.fullmatch(text)
    if match is None or not (match.group(2) or match.group(3)):
        raise NumberError(text, Refused.SYNTAX)
    sign, whole, fraction, exponent = (g or "" for g in match.groups())
    digits = (whole + fraction).replace("_", "")
    exp10 = int(exponent.replace("_", "") or "0") - len(fraction.replace("_", ""))
    significant = digits.lstrip("0")
    stripped = significant.rstrip("0")
    exp10 += len(significant) - len(stripped)
    negative = sign == "-"
    if not stripped:
        return -0.0 if negative else 0.0
    if len(stripped) > MAX_DIGITS:
        raise NumberError(text, Refused.TOO_PRECISE)
    magnitude = len(stripped) + exp10  # the value lies in [10^(magnitude-1), 10^magnitude)
    if magnitude > 39:
        raise NumberError(text, Refused.TOO_LARGE)
    if magnitude < -37:
        return -0.0 if negative else 0.0
    value = Fraction(int(stripped)) * Fraction(10) ** exp10
    exp2 = value.numerator.bit_length() - value.denominator.bit_length() - _MANTISSA_BITS
    while value >= Fraction(2) ** (exp2 + _MANTISSA_BITS):
        exp2 += 1
    while value < Fraction(2) ** (exp2 + _MANTISSA_BITS - 1):
        exp2 -= 1
    mantissa = round(value / Fraction(2) ** exp2)  # Fraction rounds half to even
    if mantissa == 1 << _MANTISSA_BITS:
        mantissa, exp2 = mantissa >> 1, exp2 + 1
    if exp2 > _MAX_EXP2:
        raise NumberError(text, Refused.TOO_LARGE)
    if exp2 < _MIN_EXP2:
        return -0.0 if negative else 0.0
    return math.ldexp(-mantissa if negative else mantissa, exp2)


def format_tenths(value: float) -> str:
    """printf("%.1f") of a float32, with -0.0 as "0.0" (number.c format_tenths)."""
    return f"{value + 0.0:.1f}"


def format_g(value: float) -> str:
    """printf("%g") of a float32 (number.c format_g)."""
    return f"{value:g}"
