"""yaml_file.read_yaml: every hostile kind refused in one line before anything is built, each
limit at its edge, and an honest YAML loader for everything else (both event sources: libyaml
and PyYAML's own parser, as on a machine whose PyYAML was built without libyaml)."""

from __future__ import annotations

import math
import os
import string
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hostile_files import KINDS, Kind, alias_bomb
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis_profiles import examples

from octogripper_ros import yaml_file
from octogripper_ros.yaml_file import (
    MAX_BYTES,
    MAX_DEPTH,
    MAX_VALUES,
    YamlFileError,
    parse_yaml,
    read_yaml,
)


@pytest.fixture(params=["libyaml", "pure_python"])
def events(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """Each test runs on both event sources the loader may have."""
    if request.param == "libyaml":
        assert yaml.__with_libyaml__, "the pinned PyYAML wheel carries libyaml"
    else:
        monkeypatch.setattr(yaml_file, "CParser", None)
    yield request.param


def refusal(text: str) -> str:
    with pytest.raises(YamlFileError) as caught:
        parse_yaml(text, "f.yaml")
    message = str(caught.value)
    assert message.startswith("f.yaml: ") and "\n" not in message and len(message) < 200
    return message


def block_nesting(depth: int) -> str:
    """Mappings in block style (libyaml's own flow limit never sees them) whose innermost
    value, 1, is `depth` values deep."""
    return "".join(f"{'  ' * i}k:\n" for i in range(depth - 2)) + f"{'  ' * (depth - 2)}k: 1\n"


@pytest.mark.parametrize("kind", KINDS, ids=[k.name for k in KINDS])
@pytest.mark.parametrize(
    "role, events",
    [
        ("profile", "libyaml"),
        ("scene", "libyaml"),
        ("params:driver", "libyaml"),
        ("scene", "pure_python"),
    ],
    indirect=["events"],
)
def test_every_hostile_kind_is_refused_in_one_line_naming_the_file(
    kind: Kind, role: str, tmp_path: Path, events: str
) -> None:
    path = tmp_path / f"{kind.name}.yaml"
    kind.write(path, role)
    if not kind.by_loader:  # a value the loader takes: its reader must quote it short
        assert read_yaml(path) is not None
        return
    with pytest.raises(YamlFileError) as caught:
        read_yaml(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "\n" not in message and len(message) < 250
    assert kind.says in message or (kind.name == "deep_nesting" and "nest" in message)


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    done = threading.Event()
    outcome: list[str] = []

    def read() -> None:
        try:
            read_yaml(fifo)
        except YamlFileError as exc:
            outcome.append(str(exc))
        done.set()

    threading.Thread(target=read, daemon=True).start()
    if not done.wait(30.0):  # a read that blocks on the FIFO never comes back
        with open(fifo, "wb"):  # let the blocked thread go
            pass
        pytest.fail("read_yaml waited on a FIFO")
    assert outcome and "is a FIFO" in outcome[0]


def test_an_alias_is_refused_however_small(events: str) -> None:
    assert "aliases are not allowed" in refusal("a: &x 1\nb: *x\n")
    assert "aliases are not allowed" in refusal("a: &x [*x]\n")  # a loop
    assert "aliases are not allowed" in refusal(alias_bomb().decode())
    assert parse_yaml("a: &x 1\n") == {"a": 1}  # an anchor alone expands nothing


def test_nesting_up_to_the_limit_is_read_and_one_deeper_is_refused(events: str) -> None:
    data: Any = parse_yaml(block_nesting(MAX_DEPTH))
    for _ in range(MAX_DEPTH - 2):
        data = data["k"]
    assert data == {"k": 1}
    assert f"nested deeper than {MAX_DEPTH}" in refusal(block_nesting(MAX_DEPTH + 1))
    assert "nest" in refusal("[" * 20000)


def test_values_up_to_the_budget_are_read_and_one_more_is_refused(events: str) -> None:
    items = MAX_VALUES - 1  # the list itself is a value
    assert parse_yaml("[" + ", ".join(["1"] * items) + "]") == [1] * items
    message = refusal("[" + ", ".join(["1"] * (items + 1)) + "]")
    assert f"more than {MAX_VALUES} values" in message and "line 1" in message
    assert "more than" in refusal("[" + ", ".join(["x"] * 200_000) + "]")


def test_a_file_up_to_the_size_limit_is_read_and_one_byte_more_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_bytes(b"a: 1\n" + b"#" * (MAX_BYTES - 6) + b"\n")
    assert read_yaml(path) == {"a": 1}
    path.write_bytes(b"a: 1\n" + b"#" * (MAX_BYTES - 5) + b"\n")
    with pytest.raises(YamlFileError, match="larger than"):
        read_yaml(path)


def test_numbers_are_read_as_ros_parameters_hold_them(events: str) -> None:
    assert parse_yaml("[1e308, 1.5e3, -.5, 1E-3, 1.0e+308, 250, .inf, -.inf]")[:7] == [
        1e308,
        1500.0,
        -0.5,
        0.001,
        1e308,
        250,
        math.inf,
    ]
    assert parse_yaml("[9223372036854775807, -9223372036854775808]") == [2**63 - 1, -(2**63)]
    assert "64-bit" in refusal("a: 9223372036854775808\n")
    assert "64-bit" in refusal("a: -9223372036854775809\n")
    message = refusal("a: 1e400\n")
    assert "1e400 is beyond the largest number" in message and "line 1, column 4" in message
    assert "beyond" in refusal("a: -1.0e+400\n")
    assert "characters" in refusal("a: " + "9" * 5000 + "\n")  # no int() of 5000 digits
    assert parse_yaml("a: '1e400'\n") == {"a": "1e400"}  # quoted: text, as written


@pytest.mark.parametrize(
    "text, words",
    [
        ("a: !!int abc\n", "!!int"),
        ("a: !!int ''\n", "!!int"),
        ("a: 2001-13-45\n", "timestamp"),
        ("a: !!python/object:os.system x\n", "constructor"),
        ("{[1]: 2}\n", "unhashable"),
        ("- 1\n---\n- 2\n", "single document"),
        ("a: [1\n", "line 2"),
        ("a: b\nc: \x07\n", "line 2, column 4: character #x0007"),
        ("a: &x 1\nb: &x 2\n", "duplicate anchor"),
    ],
)
def test_bad_yaml_is_one_line_that_says_where_and_what(text: str, words: str, events: str) -> None:
    assert words in refusal(text)


def test_a_lone_surrogate_in_text_is_refused() -> None:
    assert "UTF-8" in refusal("a: \udcff\n")


def test_kinds_of_path_that_are_no_file_are_named(tmp_path: Path) -> None:
    with pytest.raises(YamlFileError, match="is a directory"):
        read_yaml(tmp_path)
    with pytest.raises(YamlFileError, match="is a character device"):
        read_yaml("/dev/null")
    with pytest.raises(YamlFileError, match="does not exist"):
        read_yaml(tmp_path / "nowhere.yaml")
    long = tmp_path / ("d" * 200) / "x.yaml"
    with pytest.raises(YamlFileError) as caught:
        read_yaml(long)
    assert len(str(caught.value)) < 200 and "x.yaml" in str(caught.value)  # the path cut short


# Plain data as a config file holds it: strings of letters never look like numbers or booleans.
WORDS = st.text(alphabet=string.ascii_letters + " ", min_size=1, max_size=12).filter(
    lambda s: s.strip() == s
)
SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(-(2**63), 2**63 - 1)
    | st.floats(allow_nan=False)
    | WORDS
)
DATA = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(WORDS, inner, max_size=5),
    max_leaves=40,
)


@settings(max_examples=examples(100), deadline=None)
@given(DATA, st.booleans())
def test_plain_data_reads_back_as_pyyaml_reads_it(data: Any, flow: bool) -> None:
    text = yaml.safe_dump(data, default_flow_style=flow)
    assert parse_yaml(text) == yaml.safe_load(text) == data


@settings(max_examples=examples(300), deadline=None)
@given(st.text(max_size=300))
def test_any_text_is_either_read_or_refused_in_one_line(text: str) -> None:
    try:
        parse_yaml(text, "f.yaml")
    except YamlFileError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 200


def test_a_path_or_key_with_a_newline_stays_on_one_line(tmp_path: Path) -> None:
    odd = tmp_path / "new\nline"
    odd.mkdir()
    with pytest.raises(YamlFileError) as caught:
        read_yaml(odd / "x.yaml")
    assert "\n" not in str(caught.value) and "new\\nline" in str(caught.value)
