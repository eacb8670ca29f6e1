"""Building validated config dataclasses from plain mappings (ROS parameters, YAML).

The node passes whatever it read; this module turns it into a dataclass or raises a
`ConfigError` that names the offending field, so a bad parameter file stops start-up with a
message a user can act on.
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any, TypeVar

from octogripper_ros.quote import number_hint, one_line, quote

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

T = TypeVar("T", bound="DataclassInstance")


class ConfigError(ValueError):
    """A bad configuration value; `field` is the dotted name of the culprit (may be empty)."""

    def __init__(self, field: str, message: str) -> None:
        field = one_line(field)  # an unknown key may be a 100 KB string, or hold a newline
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)


def check(ok: bool, field: str, message: str) -> None:
    """Raise `ConfigError(field, message)` unless `ok`."""
    if not ok:
        raise ConfigError(field, message)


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


def from_mapping(cls: type[T], data: Mapping[str, Any] | None, where: str = "") -> T:
    """Build dataclass `cls` from `data`; missing keys keep their defaults.

    Unknown keys are errors (a typo in a YAML file must not be silently ignored). `where`
    prefixes field names in messages, e.g. "alpha_9.yaml: contact".
    """
    prefix = f"{where}." if where else ""
    if data is None:
        data = {}
    check(
        isinstance(data, Mapping),
        where or cls.__name__,
        f"expected a mapping, got {type(data).__name__}",
    )
    hints = typing.get_type_hints(cls)
    known = {f.name for f in fields(cls)}
    unknown = sorted(str(k) for k in data if k not in known)
    check(
        not unknown,
        f"{prefix}{unknown[0]}" if unknown else "",
        f"unknown field (known fields: {', '.join(sorted(known))})",
    )
    kwargs = {k: _coerce(v, hints[k], f"{prefix}{k}") for k, v in data.items()}
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        # Validation names "Class.field"; re-anchor it to where the value came from.
        name = exc.field.split(".", 1)[-1]
        raise ConfigError(f"{prefix}{name}", exc.message) from None
