"""What a parameter is, without ROS: its name, default, description, range, choices and when a
new value takes effect; and the check of a value against it.

The nodes declare these specs (nodes/common.py turns each into a ROS ParameterDescriptor), and a
board plug-in carries the specs of the parameters it reads (link/ports.py
`BoardPlugin.parameters`), so the driver declares a board's parameters without knowing the board.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from .quote import number_hint, quote
from .settings import SettingsError


class Change(StrEnum):
    """When a new value of a parameter takes effect."""

    STARTUP = "read at start-up"  # read-only afterwards
    CONFIGURE = "read at configure"  # lifecycle nodes: set it while unconfigured
    LIVE = "applied at once"


@dataclass(frozen=True)
class Param:
    name: str
    default: Any  # its type is the parameter's type
    description: str
    low: float | None = None  # the range, both ends included (both or neither)
    high: float | None = None
    choices: Sequence[str] = ()
    change: Change = Change.STARTUP


def coerce(spec: Param, value: Any) -> Any:
    """Check a parameter's value against its spec; ints are fine where floats are expected
    (`-p publish_rate_hz:=100` is what people type). SettingsError names the parameter."""
    kind = type(spec.default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type(value) is not kind:
        raise SettingsError(
            f"parameter '{spec.name}' must be of type {kind.__name__}, "
            f"got {quote(value)}{number_hint(value)}"
        )
    if spec.low is not None and spec.high is not None and not spec.low <= value <= spec.high:
        raise SettingsError(
            f"parameter '{spec.name}' = {value!r} is out of range [{spec.low}, {spec.high}]"
        )
    if spec.choices and value not in spec.choices:
        raise SettingsError(
            f"parameter '{spec.name}' is {quote(value)}; expected one of {list(spec.choices)}"
        )
    return value
