"""What every node of the package shares: environment, parameter declaration, start-up."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node


def confine_dds_to_localhost() -> None:
    """Keep discovery on this machine unless the caller chose otherwise (before rclpy.init)."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


class ParameterError(ValueError):
    """A parameter value the node cannot start with; the message names the parameter."""


@dataclass(frozen=True)
class Param:
    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    choices: Sequence[str] = ()

    def descriptor(self) -> ParameterDescriptor:
        text = self.description
        if self.choices:
            text += f" (one of: {', '.join(self.choices)})"
        d = ParameterDescriptor(description=text, read_only=True)
        if self.low is not None and self.high is not None:
            if isinstance(self.default, float):
                d.floating_point_range = [
                    FloatingPointRange(from_value=float(self.low), to_value=float(self.high))
                ]
            elif isinstance(self.default, int) and not isinstance(self.default, bool):
                d.integer_range = [IntegerRange(from_value=int(self.low), to_value=int(self.high))]
        return d


def _coerce(spec: Param, value: Any) -> Any:
    """Check a parameter's value against its spec; ints are fine where floats are expected
    (`-p publish_rate_hz:=100` is what people type)."""
    kind = type(spec.default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type(value) is not kind:
        raise ParameterError(
            f"parameter '{spec.name}' must be of type {kind.__name__}, got {value!r}"
        )
    if spec.low is not None and spec.high is not None and not spec.low <= value <= spec.high:
        raise ParameterError(
            f"parameter '{spec.name}' = {value!r} is out of range [{spec.low}, {spec.high}]"
        )
    if spec.choices and value not in spec.choices:
        raise ParameterError(
            f"parameter '{spec.name}' is {value!r}; expected one of {list(spec.choices)}"
        )
    return value


def declare_all(node: Node, params: Sequence[Param]) -> dict[str, Any]:
    """Declare each parameter with its descriptor; return the values, or raise ParameterError."""
    values: dict[str, Any] = {}
    for spec in params:
        descriptor = spec.descriptor()
        descriptor.dynamic_typing = True  # so a wrong type reaches _coerce and its message
        try:
            value = node.declare_parameter(spec.name, spec.default, descriptor).value
        except (
            InvalidParameterValueException,
            InvalidParameterTypeException,
            ParameterException,
        ) as exc:
            raise ParameterError(f"parameter '{spec.name}': {exc}") from exc
        values[spec.name] = _coerce(spec, value)
    return values


def make_executor(context: Any = None) -> Any:
    """The executor every entry point of the package spins its nodes with.

    Single-threaded on purpose: rclpy's MultiThreadedExecutor busy-waits a whole core as soon
    as a subscription carries traffic (measured: 1.0 CPU and a 200 Hz stream cut to 50 Hz),
    while the single-threaded one serves the same graph at 0.25 CPU. Nothing here needs more
    threads: the serial I/O has its own, and a grip that waits is a coroutine.
    """
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor(context=context)


def run_node(make: Callable[[], Node]) -> int:
    """Start rclpy, build the node, spin it; a bad parameter ends it with one clear line."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    confine_dds_to_localhost()
    # A thread woken by serial data waits for the GIL up to the switch interval (5 ms by
    # default), which alone would blow the telemetry latency budget; 0.5 ms keeps it small.
    sys.setswitchinterval(float(os.environ.get("OCTOGRIPPER_SWITCH_INTERVAL_S", "0.0005")))
    rclpy.init(args=sys.argv)
    node: Node | None = None
    try:
        node = make()
        executor = make_executor()
        executor.add_node(node)
        executor.spin()
    except ParameterError as exc:
        print(
            f"[{make.__name__ if hasattr(make, '__name__') else 'node'}] error: {exc}",
            file=sys.stderr,
        )
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
