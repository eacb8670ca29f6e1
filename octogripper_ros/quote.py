"""Values quoted in error messages, cut short: a message is one line a person can read.

A hostile file or parameter can hold a 200 000-item list or a megabyte string; a message that
quotes it whole is a megabyte line (and its repr alone can take seconds). `quote` looks at no
more of the value than it shows.
"""

from __future__ import annotations

import math
import reprlib

LIMIT = 60  # characters of a quoted value, at most


def _repr() -> reprlib.Repr:
    short = reprlib.Repr()
    short.maxlevel, short.maxlist, short.maxtuple, short.maxdict, short.maxset = 2, 4, 4, 4, 4
    short.maxstring = short.maxother = short.maxlong = LIMIT
    return short


_SHORT = _repr()


def clip(text: str, limit: int = LIMIT) -> str:
    """`text` cut to `limit` characters, its middle replaced by '...' when it is longer."""
    if len(text) <= limit:
        return text
    head = (limit - 3) // 2
    return f"{text[:head]}...{text[len(text) - (limit - 3 - head) :]}"


def one_line(text: str, limit: int = LIMIT) -> str:
    """`text` as a message names it (a key, a path): cut to `limit`, and escaped as repr
    escapes it if it holds a newline, an escape code or any other unprintable character."""
    return clip(text if text.isprintable() else repr(text)[1:-1], limit)


def quote(value: object, limit: int = LIMIT) -> str:
    """repr(value), shortened: at most `limit` characters, however big the value is."""
    try:
        text = _SHORT.repr(value)
    except ValueError:  # an int too long for str() (sys.get_int_max_str_digits)
        text = f"<a {type(value).__name__} too long to show>"
    return clip(text, limit)


def number_hint(value: object) -> str:
    """Why a value that looks like a number is not one ('' if it does not look like one):
    rcl reads 1e400 as text (beyond float range); a quoted number is text."""
    if not isinstance(value, str):
        return ""
    try:
        number = float(value)
    except ValueError:
        return ""
    if math.isinf(number) and "inf" not in value.lower():
        return " (beyond the largest number, about 1.8e+308, so it was read as text)"
    return " (text that looks like a number: remove the quotes)"
