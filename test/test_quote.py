"""quote: a value in an error message is cut short, whatever its size, and a number written as
text says why it is not a number."""

from __future__ import annotations

from octogripper_ros.quote import LIMIT, clip, number_hint, one_line, quote


def test_a_huge_value_is_quoted_in_a_few_dozen_characters() -> None:
    for value in (["x"] * 200_000, "y" * 1_000_000, {str(i): [i] * 1000 for i in range(1000)}):
        text = quote(value)
        assert len(text) <= LIMIT and "..." in text


def test_a_short_value_is_quoted_as_repr() -> None:
    assert quote("sheet") == "'sheet'" and quote(250.0) == "250.0" and quote([1, 2]) == "[1, 2]"


def test_a_nested_or_recursive_value_is_quoted_short() -> None:
    loop: list[object] = []
    loop.append(loop)
    assert len(quote(loop)) <= LIMIT
    assert len(quote([[[[[[1]]]]]])) <= LIMIT


def test_an_int_too_long_for_str_is_named_not_shown() -> None:
    assert quote(10**10000) == "<a int too long to show>"


def test_clip_keeps_both_ends() -> None:
    assert clip("abcdefghij", 7) == "ab...ij" and clip("short", 7) == "short"
    assert len(clip("z" * 500, 60)) == 60


def test_a_number_written_as_text_says_why() -> None:
    assert "beyond the largest number" in number_hint("1e400")
    assert "beyond the largest number" in number_hint("-1e999")
    assert "remove the quotes" in number_hint("250")
    assert number_hint("inf") == " (text that looks like a number: remove the quotes)"
    assert number_hint("sheet") == "" and number_hint(250.0) == "" and number_hint(None) == ""


def test_one_line_escapes_what_would_break_the_line_and_cuts_it_short() -> None:
    assert one_line("task\nx") == "task\\nx" and one_line("\x1b[2Jwipe") == "\\x1b[2Jwipe"
    assert one_line("café") == "café"  # printable text stays as it is
    assert len(one_line("k" * 100_000)) == LIMIT
