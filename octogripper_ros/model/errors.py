"""Errors of the actuator model: each one names the input that broke it.

The model never returns NaN or a silently wrong shape; at an edge it raises one of these.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from _typeshed import ConvertibleToFloat


class ModelError(ValueError):
    """An input outside what the model can represent (bad design or material parameter)."""

    def __init__(self, parameter: str, value: object, reason: str) -> None:
        self.parameter = parameter
        self.value = value
        self.reason = reason
        super().__init__(f"{parameter}={value!r}: {reason}")

    def __reduce__(self) -> tuple[type[ModelError], tuple[str, object, str]]:
        # picklable with its three fields (a process pool sends errors back by pickling)
        return (type(self), (self.parameter, self.value, self.reason))


class ConvergenceError(ModelError):
    """A solver failed at a given input (limit point, locking, unstable step, ...)."""


def require_finite(name: str, value: ConvertibleToFloat) -> float:
    """Return value as float, or raise ModelError if it is NaN/inf."""
    v = float(value)
    if v != v or v in (float("inf"), float("-inf")):
        raise ModelError(name, value, "must be a finite number")
    return v
