"""The one way the package reads a YAML file: profiles, scenes, parameter files.

Every file a user names may be hostile: a 1 KB file of nested aliases expands to gigabytes, 20 000
nested brackets overflow a recursive parser, a FIFO blocks a plain read forever, /dev/zero never
ends. `read_yaml` refuses each before anything is built, with one short line naming the file:

* only a regular file of at most `MAX_BYTES`, UTF-8 text (a directory, a device, a FIFO is named
  as such; a FIFO is never waited on);
* no aliases (`*name`): rcl refuses them in parameter files, and an alias bomb is nothing but
  aliases; at most `MAX_VALUES` values (a 200 000-item list stops at the first 10 000), nested
  at most `MAX_DEPTH` deep;
* numbers as ROS parameters hold them: an int fits 64 bits, a float is finite unless written as
  `.inf`. `1e308` is a number (YAML 1.2, as rcl reads parameter files; PyYAML's YAML 1.1 reads
  it as text), `1e400` is refused as beyond the largest float.
"""

from __future__ import annotations

import errno
import math
import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

try:
    from yaml._yaml import CParser
except ImportError:  # PyYAML built without libyaml
    CParser = None  # type: ignore[assignment, misc]
from yaml.composer import Composer
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.error import MarkedYAMLError
from yaml.events import Event
from yaml.nodes import Node
from yaml.reader import ReaderError
from yaml.resolver import Resolver

from .quote import clip, one_line

MAX_BYTES = 1 << 20  # 1 MiB: the package's own files are a few KB
MAX_VALUES = 10_000  # scalars, lists and mappings, aliases expanded
MAX_DEPTH = 64
MAX_NUMBER_CHARS = 64  # longer than any int64 or float64 written out (with '_' separators)
INT64 = 1 << 63
PATH_SHOWN = 120  # characters of a path quoted in a message

# YAML 1.2 floats, as rcl reads them too; YAML 1.1 (PyYAML) reads 1e5, 1.5e5, -.5 as text. Ints
# (and PyYAML's own floats) match their resolvers first.
_FLOAT_12 = re.compile(r"^[-+]?(?:\.[0-9][0-9_]*|[0-9][0-9_]*(?:\.[0-9_]*)?)(?:[eE][-+]?[0-9]+)?$")


class YamlFileError(ValueError):
    """A file `read_yaml` refused; the message is one line that names the file."""

    def __init__(self, path: str | os.PathLike[str], problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{shown(path)}: {problem}")


def shown(path: str | os.PathLike[str]) -> str:
    """A path as messages quote it: cut in the middle if it is very long, escaped if it holds
    a newline (a file name may)."""
    return one_line(str(path), PATH_SHOWN)


INT_TAG, FLOAT_TAG = "tag:yaml.org,2002:int", "tag:yaml.org,2002:float"


def _refused(problem: str, mark: Any) -> ConstructorError:
    return ConstructorError(None, None, problem, mark)


class _BoundedLoader(Composer, SafeConstructor, Resolver):
    """PyYAML's safe loader without aliases, with a budget of values and depth, checked while
    the document is composed (before anything is constructed). The events come from libyaml
    where PyYAML has it (C speed, no recursion), else from PyYAML's own parser (no recursion
    either)."""

    def __init__(self, text: str) -> None:
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self._events: Any = CParser(text) if CParser is not None else yaml.SafeLoader(text)
        self.values = 0
        self.depth = 0

    def check_event(self, *choices: type[Event]) -> bool:
        return bool(self._events.check_event(*choices))

    def peek_event(self) -> Any:
        return self._events.peek_event()

    def get_event(self) -> Any:
        return self._events.get_event()

    def dispose(self) -> None:
        self._events.dispose()

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            problem = (
                f"alias *{clip(str(event.anchor), 20)}: aliases are not allowed (as in ROS "
                "parameter files); write the value out"
            )
            raise _refused(problem, event.start_mark)
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _refused(f"nested deeper than {MAX_DEPTH}", event.start_mark)
        self.values += 1
        if self.values > MAX_VALUES:
            raise _refused(f"more than {MAX_VALUES} values", event.start_mark)
        node = super().compose_node(parent, index)
        self.depth -= 1
        return node

    def construct_object(self, node: Node, deep: bool = False) -> Any:
        """Numbers as a ROS parameter holds them; any other value the text cannot be (a
        '!!int abc', a date 2001-13-45) a YAML error at its place, not an exception."""
        number = node.tag in (INT_TAG, FLOAT_TAG)
        if number and len(str(node.value)) > MAX_NUMBER_CHARS:
            problem = f"a number of {len(node.value)} characters is longer than any int64 or float"
            raise _refused(problem, node.start_mark)
        try:
            value = super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except Exception as exc:
            problem = f"cannot read it as !!{node.tag.rsplit(':', 1)[-1]}: {exc}"
            raise _refused(problem, node.start_mark) from None
        if node.tag == INT_TAG and not -INT64 <= value < INT64:
            raise _refused(f"{node.value} does not fit a 64-bit integer", node.start_mark)
        if node.tag == FLOAT_TAG and math.isinf(value) and "inf" not in node.value.lower():
            problem = (
                f"{node.value} is beyond the largest number (about 1.8e+308); "
                "write .inf if infinity is meant"
            )
            raise _refused(problem, node.start_mark)
        return value


_BoundedLoader.add_implicit_resolver(FLOAT_TAG, _FLOAT_12, list("-+.0123456789"))


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _read_bytes(path: Path) -> bytes:
    """At most MAX_BYTES + 1 bytes of a regular file, never blocking on what is not one."""
    try:
        mode = path.stat().st_mode
        if not stat.S_ISREG(mode):
            raise YamlFileError(path, f"is {_kind(mode)}, not a file")
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as exc:
        if exc.errno == errno.ENOENT:
            raise YamlFileError(path, "does not exist") from None
        raise YamlFileError(path, f"cannot read it: {exc.strerror or exc}") from None
    with os.fdopen(fd, "rb") as handle:
        mode = os.fstat(fd).st_mode  # it may have been swapped since the stat
        if not stat.S_ISREG(mode):
            raise YamlFileError(path, f"is {_kind(mode)}, not a file")
        try:
            data = handle.read(MAX_BYTES + 1)
        except OSError as exc:
            raise YamlFileError(path, f"cannot read it: {exc.strerror or exc}") from None
    if len(data) > MAX_BYTES:
        raise YamlFileError(path, f"is larger than {MAX_BYTES // 1024} KiB: not a config file")
    return data


def _problem(exc: yaml.YAMLError, text: str) -> str:
    """A PyYAML error in one short line: where, and what (and what it was in, if said)."""
    if isinstance(exc, ReaderError):  # a character YAML forbids, found before parsing
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - text.rfind("\n", 0, exc.position)
        known = isinstance(exc.character, int)
        what = f"character #x{exc.character:04x} is not allowed" if known else exc.reason
        return f"not valid YAML: line {line}, column {column}: {what}"
    if not isinstance(exc, MarkedYAMLError):
        return f"not valid YAML: {clip(' '.join(str(exc).split()), 100)}"
    mark, context = exc.problem_mark or exc.context_mark, exc.context or ""
    if context and exc.context_mark and exc.problem_mark:
        context += f" at line {exc.context_mark.line + 1}"
    problem = ", ".join(t for t in (context, exc.problem) if t)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
    return f"not valid YAML: {where}{clip(' '.join(problem.split()), 100)}"


def parse_yaml(text: str, source: str | os.PathLike[str] = "<text>") -> Any:
    """The document in `text` (None if empty), within the budget above; YamlFileError names
    `source`."""
    try:
        loader = _BoundedLoader(text)
    except yaml.YAMLError as exc:  # PyYAML's reader checks every character first
        raise YamlFileError(source, _problem(exc, text)) from None
    except UnicodeError:  # a lone surrogate: no file decoded as UTF-8 holds one
        raise YamlFileError(source, "not valid YAML: not encodable as UTF-8") from None
    try:
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        raise YamlFileError(source, _problem(exc, text)) from None
    finally:
        loader.dispose()


def read_yaml(path: str | os.PathLike[str]) -> Any:
    """The YAML document in file `path` (None if it is empty); YamlFileError, one line naming
    the file, if it is not a small regular UTF-8 file holding a bounded YAML document."""
    path = Path(path)
    data = _read_bytes(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise YamlFileError(path, f"not a text file (not UTF-8 at byte {exc.start})") from None
    return parse_yaml(text, path)
