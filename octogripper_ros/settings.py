"""Typed settings from plain mappings (parameters, YAML files), and the one error a bad one raises.

Every layer builds its settings dataclasses here: the task's profiles (TaskConfig,
ContactConfig), the driver's (SafetyEnvelope, LinkSettings, HardwareSettings), a board plug-in's
(SimSettings). A value a program cannot run with raises `SettingsError`, one line that names the
culprit, wherever it was found: a profile's field, a driver parameter, a ROS parameter a node
checks; a node ends on one with that line and exit status 2 (nodes/common.py `run_node`).
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any, TypeVar

from .quote import number_hint, one_line, quote

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

T = TypeVar("T", bound="DataclassInstance")


class SettingsError(ValueError):
    """A setting a program cannot run with; its text is one line that names the culprit.

    `problem` says what is wrong. `field` is the culprit's dotted name where the problem does
    not name it itself ('task.wrap_kpa', 'TaskConfig.wrap_kpa'; '' for "parameter 'port': ..."),
    `source` where the value came from (a profile's file, 'ros parameters'; may be ''). The text
    is "source: field: problem", the empty parts left out.
    """

    def __init__(self, problem: str, field: str = "", source: str = "") -> None:
        self.problem = problem
        self.field = one_line(field)  # an unknown key may be a 100 KB string, or hold a newline
        self.source = source
        super().__init__(": ".join(part for part in (source, self.field, problem) if part))

    def __reduce__(self) -> tuple[type[SettingsError], tuple[str, str, str]]:
        return type(self), (self.problem, self.field, self.source)


def check(ok: bool, field: str, problem: str) -> None:
    """Raise `SettingsError(problem, field)` unless `ok`."""
    if not ok:
        raise SettingsError(problem, field)


def check_finite(obj: DataclassInstance) -> None:
    """Every float field of dataclass `obj` must be finite (NaN/inf never make sense here)."""
    cls = type(obj).__name__
    for f in fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, float):
            check(math.isfinite(value), f"{cls}.{f.name}", f"must be finite (got {value!r})")


def check_at_least(obj: object, low: float, *names: str, strict: bool = False) -> None:
    """Every named field of `obj` must be >= low (> low when `strict`)."""
    cls = type(obj).__name__
    for name in names:
        value = getattr(obj, name)
        ok = value > low if strict else value >= low
        check(ok, f"{cls}.{name}", f"must be {'>' if strict else '>='} {low} (got {value})")


def _coerce(value: Any, hint: Any, field: str) -> Any:
    """Check `value` against a simple type hint; ints are accepted where floats are expected."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        if len(inner) == 1:
            return _coerce(value, inner[0], field)
    if origin is tuple:
        (item, *_rest) = typing.get_args(hint)
        check(
            isinstance(value, list | tuple), field, f"expected a list, got {type(value).__name__}"
        )
        return tuple(_coerce(v, item, f"{field}[{i}]") for i, v in enumerate(value))
    if hint is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        check(ok, field, f"expected a number, got {quote(value)}{number_hint(value)}")
        return float(value)
    if hint is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
        check(ok, field, f"expected an integer, got {quote(value)}")
        return value
    if hint is bool:
        check(isinstance(value, bool), field, f"expected true/false, got {quote(value)}")
        return value
    if hint is str:
        check(isinstance(value, str), field, f"expected a string, got {quote(value)}")
        return value
    raise TypeError(f"{field}: unsupported field type {hint!r}")  # a bug in the dataclass


def from_mapping(
    cls: type[T],
    data: Mapping[str, Any] | None,
    where: str = "",
    *,
    prefix: str = "",
    shared: bool = False,
    **given: Any,
) -> T:
    """Build dataclass `cls` from `data`, where each field is the key `prefix` + its name;
    missing keys keep their defaults, and `given` sets fields outright (nested settings).

    Each value is checked against its field's type (an int is fine where a float is expected).
    A key that names no field is an error (a typo in a YAML file must not be silently
    ignored), unless `shared`: one mapping that holds the keys of several settings (the
    driver's parameters). `where` prefixes names in messages, e.g. "alpha_9.yaml: contact".
    """
    dotted = f"{where}." if where else ""
    if data is None:
        data = {}
    check(
        isinstance(data, Mapping),
        where or cls.__name__,
        f"expected a mapping, got {type(data).__name__}",
    )
    hints = typing.get_type_hints(cls)
    own = {prefix + f.name: f.name for f in fields(cls) if f.name not in given}
    if not shared:
        unknown = sorted(str(k) for k in data if k not in own)
        check(
            not unknown,
            f"{dotted}{unknown[0]}" if unknown else "",
            f"unknown field (known fields: {', '.join(sorted(own))})",
        )
    kwargs = {
        own[key]: _coerce(value, hints[own[key]], f"{dotted}{key}")
        for key, value in data.items()
        if key in own
    }
    try:
        return cls(**kwargs, **given)
    except SettingsError as exc:
        # Validation names "Class.field"; re-anchor it to where the value came from.
        name = exc.field.split(".", 1)[-1]
        raise SettingsError(exc.problem, f"{dotted}{prefix}{name}") from None
