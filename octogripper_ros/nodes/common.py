"""What every node of the package shares: environment, parameters, clocks, start-up."""

from __future__ import annotations

import difflib
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from itertools import chain
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node

from ..parameters import Change, Param, coerce
from ..quote import one_line, quote
from ..settings import SettingsError
from ..yaml_file import YamlFileError, parse_yaml, read_yaml, shown
from .stop_signals import StopSignals

# Declared by rclpy itself on every node; a parameter file may set them.
RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})


def confine_dds_to_localhost() -> None:
    """Keep discovery on this machine unless the caller chose otherwise (before rclpy.init)."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def steady_clock() -> Clock:
    """The clock hardware timing runs on: never paused or rewound by a simulator's /clock."""
    return Clock(clock_type=ClockType.STEADY_TIME)


def steady_now() -> float:
    """Seconds on the same steady clock as `steady_clock()` timers (CLOCK_MONOTONIC)."""
    return time.monotonic()


def descriptor(spec: Param) -> ParameterDescriptor:
    """The spec as `ros2 param describe` shows it: the description with when a change takes
    effect and the choices, read-only if read at start-up, its range as the value's type."""
    text = f"{spec.description} [{spec.change.value}]"
    if spec.choices:
        text += f" (one of: {', '.join(spec.choices)})"
    d = ParameterDescriptor(description=text, read_only=spec.change is Change.STARTUP)
    if spec.low is not None and spec.high is not None:
        if isinstance(spec.default, float):
            d.floating_point_range = [
                FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high))
            ]
        elif isinstance(spec.default, int) and not isinstance(spec.default, bool):
            d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high))]
    return d


def declare_all(node: Node, params: Sequence[Param]) -> dict[str, Any]:
    """Declare each parameter with its descriptor; return the values, or raise SettingsError.

    The node must be built with `automatically_declare_parameters_from_overrides=True`: every
    key a parameter file or `-p` sets is then visible, so once the node has declared all its
    parameters, `check_no_unknown_parameters` stops it on a key none matches (a typo) instead
    of ignoring it. Those auto-declared entries are re-declared here with the real
    descriptor; the override's value stays.
    """
    values: dict[str, Any] = {}
    for spec in params:
        described = descriptor(spec)
        described.dynamic_typing = True  # so a wrong type reaches coerce() and its message
        try:
            if node.has_parameter(spec.name):
                node.undeclare_parameter(spec.name)
            value = node.declare_parameter(spec.name, spec.default, described).value
        except (
            InvalidParameterValueException,
            InvalidParameterTypeException,
            ParameterException,
        ) as exc:
            raise SettingsError(f"parameter '{spec.name}': {exc}") from exc
        values[spec.name] = coerce(spec, value)
    return values


def check_no_unknown_parameters(node: Node, params: Sequence[Param]) -> None:
    """Raise SettingsError naming the first key set for this node that is none of `params`
    (all the node declares: call it once everything is declared)."""
    declared = {spec.name for spec in params}
    for name in sorted(node.list_parameters([], 0).names):
        if name in declared or name in RCLPY_PARAMETERS or name.startswith("qos_overrides."):
            continue
        close = difflib.get_close_matches(name, sorted(declared), n=1, cutoff=0.6)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise SettingsError(
            f"parameter '{one_line(name)}' is not a parameter of {node.get_name()}{hint}"
        )


def read_all(node: Node, params: Sequence[Param]) -> dict[str, Any]:
    """The parameters' present values (as checked when they were set)."""
    return {spec.name: coerce(spec, node.get_parameter(spec.name).value) for spec in params}


def make_executor(context: Any = None) -> Any:
    """The executor every entry point of the package spins its nodes with.

    Single-threaded on purpose: rclpy's MultiThreadedExecutor busy-waits a whole core as soon
    as a subscription carries traffic (measured: 1.0 CPU and a 200 Hz stream cut to 50 Hz),
    while the single-threaded one serves the same graph at 0.25 CPU. Nothing here needs more
    threads: the serial I/O has its own, and a grip that waits is a coroutine.
    """
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor(context=context)


def _among_ros_arguments(argv: Sequence[str]) -> list[bool]:
    """For each argument: is it inside `--ros-args ... [--]` (the two markers counted in)."""
    inside, in_ros_args = [], False
    for arg in argv:
        if arg == "--ros-args":
            in_ros_args = True
        inside.append(in_ros_args)
        if arg == "--":
            in_ros_args = False
    return inside


def ros_arguments(argv: Sequence[str], *flags: str) -> list[str]:
    """The values given to `flags` (e.g. `--params-file`) among a command line's ROS arguments."""
    inside = _among_ros_arguments(argv)
    return [
        argv[i + 1]
        for i, arg in enumerate(argv[:-1])
        if inside[i] and arg in flags and inside[i + 1]
    ]


def parameter_problem(name: str, value: Any) -> str:
    """Why no node could take this parameter, in one line ('' if one could). rclpy declares
    every override itself before the node reads any: an empty list (no type) or an empty name
    there was a traceback; a list of mixed types or a mapping rcl refuses in two lines."""
    if not name or "\0" in name or any(c.isspace() for c in name):
        return f"parameter name {quote(name)} is not a name ROS can use"
    if isinstance(value, dict):
        return f"parameter {quote(name)} is a mapping; a parameter holds one value or a list"
    if not isinstance(value, list):
        return ""
    if not value:
        return (
            f"parameter {quote(name)} is an empty list: ROS cannot tell its type (give an element)"
        )
    if len({type(item) for item in value}) > 1 or type(value[0]) not in (bool, int, float, str):
        return (
            f"parameter {quote(name)} is {quote(value)}: a list holds booleans, integers, floats "
            "or strings, all of one type"
        )
    return ""


def non_ros_arguments(argv: Sequence[str]) -> list[str]:
    """A command line's arguments (after the program) outside `--ros-args ... [--]`. Read here,
    not by rcl's parser, which raises on the hostile values the checks below are for."""
    inside = _among_ros_arguments(argv)
    return [arg for i, arg in enumerate(argv) if i > 0 and not inside[i]]


def usage(executable: str, doc: str | None) -> str:
    """What `<executable> --help` prints: how to pass parameters, where they are described."""
    about = [line.partition(": ")[2] for line in (doc or "").strip().splitlines()[:1]]
    return "\n".join(
        [
            f"usage: ros2 run octogripper_ros {executable} "
            "[--ros-args [-p NAME:=VALUE]... [--params-file FILE]... [-r __ns:=/NAMESPACE]]",
            *about,
            "Parameters: docs/ROS_NODES.md; on a running node: ros2 param list / describe.",
        ]
    )


def override_problem(rule: str) -> str:
    """Why rcl should not be handed this `-p [node:]name:=value` rule, in one line ('' if it
    looks fine): its value is YAML to rcl, read first within yaml_file's budget (20 000 nested
    '[' made rcl print three lines, one of them the whole value)."""
    target, assigns, value = rule.partition(":=")
    if not assigns:
        return ""  # rcl's own message names a rule without ':='
    try:
        parsed = parse_yaml(value, f"-p {target}")
    except YamlFileError as exc:
        return f"parameter {quote(target)}: {exc.problem}"
    return parameter_problem(target.rpartition(":")[2], parsed)


def _file_parameters(data: Any) -> Iterator[tuple[str, Any]]:
    """(name, value) of every parameter under any `ros__parameters` of a parameter file; a
    nested mapping there is a dotted name."""
    if not isinstance(data, dict):
        return
    for key, value in data.items():
        if key == "ros__parameters" and isinstance(value, dict):
            yield from _flattened(value, "")
        else:
            yield from _file_parameters(value)


def _flattened(values: dict[Any, Any], prefix: str) -> Iterator[tuple[str, Any]]:
    for key, value in values.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and value:
            yield from _flattened(value, f"{name}.")
        else:
            yield name, value


def params_file_problem(path: str) -> str:
    """Why rcl could not (or should not) read this parameter file, in one line ('' if it looks
    readable): read first by yaml_file.read_yaml, so a hostile file never reaches rcl."""
    try:
        data = read_yaml(path)
    except YamlFileError as exc:
        return f"parameter file {exc}"
    if not isinstance(data, dict):
        return (
            f"parameter file {shown(path)}: expected node names mapping to 'ros__parameters', "
            f"got {type(data).__name__}"
        )
    problems = (parameter_problem(name, value) for name, value in _file_parameters(data))
    if problem := next(filter(None, problems), ""):
        return f"parameter file {shown(path)}: {problem}"
    return ""


def run_node(make: Callable[[], Node]) -> int:
    """Start rclpy, build the node, spin it until it is shut down (a lifecycle `shutdown` too).

    SIGINT, SIGTERM and SIGHUP stop it the same orderly way (nodes/stop_signals.py), exit status
    0: the node ends first (the driver vents and says so), the ROS context after it. So does an
    exception, which is then raised. A bad parameter or parameter file ends it with one clear
    line and exit status 2.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.signals import SignalHandlerOptions
    from rclpy.task import Future

    name = getattr(make, "__name__", "node")
    if {"-h", "--help"} & set(non_ros_arguments(sys.argv)):
        print(usage(Path(sys.argv[0]).stem, sys.modules[make.__module__].__doc__))
        return 0
    confine_dds_to_localhost()
    files = map(params_file_problem, ros_arguments(sys.argv, "--params-file"))
    rules = map(override_problem, ros_arguments(sys.argv, "-p", "--param"))
    if problem := next(filter(None, chain(files, rules)), ""):  # the first, read no further
        print(f"[{name}] error: {problem}", file=sys.stderr)
        return 2
    # A thread woken by serial data waits for the GIL up to the switch interval (5 ms by
    # default), which alone would blow the telemetry latency budget; 0.5 ms keeps it small.
    sys.setswitchinterval(float(os.environ.get("OCTOGRIPPER_SWITCH_INTERVAL_S", "0.0005")))
    signals = StopSignals.install()
    if signals.received:  # during the imports: nothing was started, nothing to stop
        signals.ignore_from_now()
        return 0
    stop: Future[str] = Future()
    made: list[Node] = []  # the node, once there is one, for the signal's thread

    def on_signal(signame: str) -> None:
        # On the signal's own thread: a node that can make itself safe at once does (the driver
        # vents: a busy executor must not delay that), then the spin ends and the node ends.
        halt = getattr(made[0], "halt", None) if made else None
        if halt is not None:
            halt(signame)
        if not stop.done():
            stop.set_result(signame)

    signals.when_stopped(on_signal)
    try:
        rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as exc:  # rcl's RCLError: a parameter file rcl could not use
        problem = " ".join(str(exc).split(", at ")[0].split())  # rcl ends lines in '\n'
        print(f"[{name}] error: {problem}", file=sys.stderr)
        signals.uninstall()
        return 2
    node: Node | None = None
    why = "an exception"
    try:
        node = make()
        made.append(node)
        if signals.received:  # while it was being made
            on_signal(signals.received)
        finished = getattr(node, "finished", None)  # a lifecycle node's shutdown transition
        if finished is not None:
            finished.add_done_callback(lambda _f: stop.done() or stop.set_result("shutdown"))
        executor = make_executor()
        executor.add_node(node)
        executor.spin_until_future_complete(stop)  # at once if a signal came meanwhile
        why = stop.result() if stop.done() else "the ROS context shut down"
    except SettingsError as exc:
        print(f"[{name}] error: {exc}", file=sys.stderr)
        return 2
    except ExternalShutdownException:
        why = "the ROS context shut down"
    finally:
        if node is not None:
            _end(node, signals.received or why)
        if rclpy.ok():
            rclpy.shutdown()
        # A second Ctrl-C or a SIGTERM right after the first (launch escalating) is a repeat
        # of a stop under way, not a kill in the teardown, to the process's very end.
        signals.ignore_from_now()
    return 0


def _end(node: Node, why: str) -> None:
    """The node's own ending while the ROS context is still up (`end(why)`: the driver vents
    and logs it), then its destruction."""
    end = getattr(node, "end", None)
    close = getattr(node, "close", None)
    if end is not None:
        end(why)
    elif close is not None:
        close()
    node.destroy_node()
