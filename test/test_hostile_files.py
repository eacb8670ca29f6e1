"""Hostile files at every entry point that reads one: exit 2 and one short line, within limits.

Each command of test/hostile_files.py (task_node's profile and parameter file, driver_node's
scene and parameter file, sim_board_node's, the demo's --scene and --profile, the standalone
simulated and emulated boards' --scene) is run as a real process on each hostile kind (an alias
bomb, 20 000 nested brackets, a 200 000-item list, binary, a FIFO, /dev/zero, ...), under 30
CPU-seconds and 1 GiB of address space: a bomb that got through would be killed, not pass. The
time and memory each refusal takes are figures (bench/file_refusals.py), never asserted here.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hostile_files import (
    ENTRY_POINTS,
    KINDS,
    SHORT,
    EntryPoint,
    Kind,
    Outcome,
    alias_bomb,
    node_argv,
    run_on,
)

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("kind", KINDS, ids=[k.name for k in KINDS])
@pytest.mark.parametrize("entry", ENTRY_POINTS, ids=[e.name for e in ENTRY_POINTS])
def test_a_hostile_file_is_refused_with_one_short_line_and_exit_2(
    entry: EntryPoint, kind: Kind, tmp_path: Path
) -> None:
    outcome = run_on(entry, kind, tmp_path)
    lines = outcome.stderr.strip().splitlines()
    shown = outcome.stderr[-2000:]
    assert outcome.returncode == 2, f"exit {outcome.returncode}: {shown}"
    assert len(lines) == 1, shown
    [line] = lines
    assert len(line) <= SHORT, line[:1000]
    assert kind.says in line, line
    assert outcome.stdout.strip() == "", outcome.stdout[-2000:]  # refused before it started


# rcl reads a `-p name:=value` value as YAML too: it gets the same budget before rcl sees it.
HOSTILE_VALUES = [
    ("deep_nesting", "[" * 20000, "nest"),
    ("alias_bomb", "{" + alias_bomb().decode().replace("\n", ", ")[:-2] + "}", "aliases are not"),
    ("long_list", "[" + "1," * 20_000 + "1]", "more than"),  # argv takes 128 KiB an argument
    ("beyond_int64", "9" * 23, "does not fit a 64-bit integer"),
    # rclpy declared these itself before the node read any: a 25-line ValueError, exit 1
    ("empty_list", "[]", "empty list"),
    # rcl refused these, after a line of its own
    ("mixed_list", "[1, a]", "all of one type"),
    ("mapping", "{a: 1}", "is a mapping"),
]


def assert_refused_in_one_line(outcome: Outcome, *says: str) -> None:
    """Exit 2 and one short line on stderr that says each of `says`."""
    lines = outcome.stderr.strip().splitlines()
    assert outcome.returncode == 2, f"exit {outcome.returncode}: {outcome.stderr[-2000:]}"
    assert len(lines) == 1 and len(lines[0]) <= SHORT, outcome.stderr[:1000]
    assert all(text in lines[0] for text in says), lines[0]


@pytest.mark.parametrize(
    ("value", "says"), [v[1:] for v in HOSTILE_VALUES], ids=[v[0] for v in HOSTILE_VALUES]
)
@pytest.mark.parametrize("node", ["driver_node", "task_node"])
def test_a_hostile_parameter_value_is_refused_with_one_short_line_and_exit_2(
    node: str, value: str, says: str, tmp_path: Path
) -> None:
    name = "port" if node == "driver_node" else "profile"
    entry = EntryPoint(node, "value", lambda f, t: node_argv(node, "-p", f"{name}:={value}"))
    outcome = run_on(entry, Kind("value", lambda path, role: None, says), tmp_path)
    assert_refused_in_one_line(outcome, f"parameter '{name}'", says)


# In a parameter file: rclpy declared these before the node read any (a traceback, exit 1),
# or rcl refused them after a line of its own.
BAD_PARAMETERS = [
    ("empty_list", "{name}: []", "empty list"),
    ("mixed_list", "{name}: [1, a]", "all of one type"),
    ("nameless", '"\\u0000{name}": x', "not a name ROS can use"),
    ("nested_empty_list", "group:\n      {name}: []", "'group.{name}' is an empty list"),
]


@pytest.mark.parametrize(
    ("line", "says"), [v[1:] for v in BAD_PARAMETERS], ids=[v[0] for v in BAD_PARAMETERS]
)
@pytest.mark.parametrize("node", ["driver_node", "task_node"])
def test_a_parameter_file_no_node_could_take_is_refused_with_one_short_line_and_exit_2(
    node: str, line: str, says: str, tmp_path: Path
) -> None:
    name = "port" if node == "driver_node" else "profile"
    text = "/**:\n  ros__parameters:\n    " + line.format(name=name) + "\n"

    def write(path: Path, role: str) -> None:
        path.write_text(text)

    kind = Kind("bad_parameter", write, says)
    entry = EntryPoint(node, "file", lambda f, t: node_argv(node, "--params-file", str(f)))
    outcome = run_on(entry, kind, tmp_path)
    assert_refused_in_one_line(outcome, "parameter file", says.format(name=name))
