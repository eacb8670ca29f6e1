"""Hostile files, and every entry point of the package that reads one (test_hostile_files, and
bench/file_refusals.py for the time and memory figures).

Each kind is written for a role, the kind of file an entry point expects: a task profile, a
scene, or a ROS parameter file for one node. Where the hostile part is a value, it goes where
that role expects a string (or a number), so the code past the loader sees it too.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from helpers import checkout_env

SHORT = 300  # characters: what a "short line" may take, the file's path included
CPU_LIMIT_S = 30  # a regression is killed (SIGXCPU) instead of running away
MEMORY_LIMIT = 1 << 30  # address space: the bombs took 1.6-4.8 GB before

# Where each role expects a string and a number: (YAML prefix, YAML suffix) around the value.
PARAMS = "/**:\n  ros__parameters:\n"
PLACES: dict[str, dict[str, tuple[str, str]]] = {
    "profile": {"str": ("task:\n  lift_service: ", "\n"), "num": ("task:\n  wrap_kpa: ", "\n")},
    "scene": {"str": ("name: ", "\n"), "num": ("object:\n  weight_n: ", "\n")},
    "params:driver": {"str": (f"{PARAMS}    port: ", "\n"), "num": (f"{PARAMS}    baud: ", "\n")},
    "params:task": {
        "str": (f"{PARAMS}    profile: ", "\n"),
        "num": (f"{PARAMS}    grip_timeout_s: ", "\n"),
    },
    "params:sim_board": {
        "str": (f"{PARAMS}    scene: ", "\n"),
        "num": (f"{PARAMS}    noise_kpa: ", "\n"),
    },
}


def _at(role: str, place: str, value: str) -> bytes:
    before, after = PLACES[role][place]
    return f"{before}{value}{after}".encode()


def _key(role: str, key: str) -> bytes:
    """A key that matches nothing (a YAML double-quoted string), where this role has keys;
    explicit (`? key`), as YAML allows an implicit one 1024 characters at most."""
    before, indent = (PARAMS, "    ") if role.startswith("params:") else ("", "")
    return f'{before}{indent}? "{key}"\n{indent}: 1\n'.encode()


def alias_bomb() -> bytes:
    """The billion laughs: nine levels of nine aliases, 432 bytes, 9**9 strings expanded."""
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"a{i}: &a{i} [{','.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    return ("\n".join(lines) + "\n").encode()


@dataclass(frozen=True)
class Kind:
    """A hostile file: `write(path, role)` makes it; `says` is what its one line must say.
    `by_loader`: yaml_file refuses it; else the loader takes it and the code that reads the
    value must refuse it, quoting it short."""

    name: str
    write: Callable[[Path, str], None]
    says: str
    by_loader: bool = True


def _content(make: Callable[[str], bytes]) -> Callable[[Path, str], None]:
    def write(path: Path, role: str) -> None:
        path.write_bytes(make(role))

    return write


KINDS = [
    Kind("alias_bomb", _content(lambda role: alias_bomb()), "aliases are not allowed"),
    Kind("deep_nesting", _content(lambda role: b"[" * 20000 + b"\n"), "nest"),
    Kind(
        "huge_list_for_a_string",
        _content(lambda role: _at(role, "str", f"[{', '.join(['x'] * 200_000)}]")),
        "more than 10000 values",
    ),
    # Within the loader's budget: the code that expects a string must quote it short.
    Kind(
        "long_list_for_a_string",
        _content(lambda role: _at(role, "str", f"[{', '.join(['x'] * 9000)}]")),
        "...",
        by_loader=False,
    ),
    Kind(
        "long_text_for_a_number",
        _content(lambda role: _at(role, "num", "x" * 500_000)),
        "...",
        by_loader=False,
    ),
    Kind("long_key", _content(lambda role: _key(role, "k" * 100_000)), "...", by_loader=False),
    Kind("newline_in_a_key", _content(lambda role: _key(role, "a\\nb")), "a\\nb", by_loader=False),
    Kind("beyond_float", _content(lambda role: _at(role, "num", "1e400")), "beyond the largest"),
    Kind("binary", _content(lambda role: b"\x89PNG\r\n\x1a\n\x00\xff\xfe" * 100), "not UTF-8"),
    Kind("not_utf8", _content(lambda role: b"name: caf\xe9\n"), "not UTF-8"),
    Kind("nul_bytes", _content(lambda role: b"name: a\x00b\n"), "#x0000 is not allowed"),
    Kind("huge_file", _content(lambda role: b"# padding\n" * 300_000), "larger than 1024 KiB"),
    Kind("directory", lambda path, role: path.mkdir(), "is a directory"),
    Kind("fifo", lambda path, role: os.mkfifo(path), "is a FIFO"),
    Kind("device", lambda path, role: path.symlink_to("/dev/zero"), "is a character device"),
    Kind("missing", lambda path, role: None, "does not exist"),
]


@dataclass(frozen=True)
class EntryPoint:
    """A command that reads a file of `role`: `argv(path, tmp)` runs it on that file."""

    name: str
    role: str
    argv: Callable[[Path, Path], list[str]]


def _module(name: str, *args: str) -> list[str]:
    return [sys.executable, "-m", f"octogripper_ros.{name}", *args]


def node_argv(name: str, *ros_args: str) -> list[str]:
    return _module(f"nodes.{name}", "--ros-args", *ros_args)


ENTRY_POINTS = [
    EntryPoint(
        "task_node.profile", "profile", lambda f, t: node_argv("task_node", "-p", f"profile:={f}")
    ),
    EntryPoint(
        "task_node.params",
        "params:task",
        lambda f, t: node_argv("task_node", "--params-file", str(f)),
    ),
    EntryPoint(
        "driver_node.sim_scene",
        "scene",
        lambda f, t: node_argv("driver_node", "-p", f"sim_scene:={f}"),
    ),
    EntryPoint(
        "driver_node.params",
        "params:driver",
        lambda f, t: node_argv("driver_node", "--params-file", str(f)),
    ),
    EntryPoint(
        "sim_board_node.scene",
        "scene",
        lambda f, t: node_argv(
            "sim_board_node", "-p", f"scene:={f}", "-p", f"link_path:={t / 'board'}"
        ),
    ),
    EntryPoint(
        "sim_board_node.params",
        "params:sim_board",
        lambda f, t: node_argv(
            "sim_board_node", "--params-file", str(f), "-p", f"link_path:={t / 'b'}"
        ),
    ),
    EntryPoint("demo.scene", "scene", lambda f, t: _module("nodes.demo", "--scene", str(f))),
    EntryPoint("demo.profile", "profile", lambda f, t: _module("nodes.demo", "--profile", str(f))),
    EntryPoint(
        "sim.scene", "scene", lambda f, t: _module("sim", "--scene", str(f), "--link", str(t / "b"))
    ),
    EntryPoint(
        "emulated.scene",
        "scene",
        lambda f, t: _module("emulated", "--scene", str(f), "--link", str(t / "b")),
    ),
]


@dataclass(frozen=True)
class Outcome:
    returncode: int
    stdout: str
    stderr: str
    seconds: float  # wall time (figures only: never asserted)
    cpu_s: float  # user + system CPU time: what the refusal cost, whatever else runs
    max_rss_kb: int  # peak resident memory of the process


def _limits() -> None:
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT_S, CPU_LIMIT_S))
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_on(entry: EntryPoint, kind: Kind, tmp: Path, timeout_s: float = 120.0) -> Outcome:
    """Write `kind` for `entry`'s role under `tmp` and run `entry` on it, within the limits.

    The output goes to files and the child is reaped with wait4, for its peak memory."""
    path = tmp / f"{kind.name}.yaml"
    kind.write(path, entry.role)
    out, err = tmp / "stdout.txt", tmp / "stderr.txt"
    t0 = time.monotonic()
    with out.open("wb") as stdout, err.open("wb") as stderr:
        process = subprocess.Popen(
            entry.argv(path, tmp),
            env=checkout_env(),
            stdin=subprocess.DEVNULL,
            stdout=stdout,
            stderr=stderr,
            preexec_fn=_limits,
        )
    deadline = t0 + timeout_s
    while True:
        pid, status, usage = os.wait4(process.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            process.kill()  # it never ended: the caller's asserts say so (exit -9)
        time.sleep(0.01)
    process.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
    return Outcome(
        process.returncode,
        out.read_text(errors="replace"),
        err.read_text(errors="replace"),
        time.monotonic() - t0,
        usage.ru_utime + usage.ru_stime,
        usage.ru_maxrss,
    )
