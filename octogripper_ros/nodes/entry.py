"""The package's executables (setup.py console scripts, so `ros2 run` and launch files).

Each takes SIGINT and SIGTERM over (nodes/stop_signals.py) before it imports rclpy and the rest,
which takes a second or two: a Ctrl-C from then on, a launch stopped right after it started
included, ends the process the orderly way with exit status 0, never with a KeyboardInterrupt
traceback and the signal's status. Before then (the interpreter's own start-up, its .pth files:
0.1-0.3 s, no project code yet) a signal has its default action (red team).
"""

from __future__ import annotations

from importlib import import_module

from .stop_signals import StopSignals


def _run(node_module: str) -> int:
    """The signals first, then the import of nodes/<node_module>.py, then its main()."""
    StopSignals.install()
    main = import_module(f"{__package__}.{node_module}").main
    code: int = main()
    return code


def driver_node() -> int:
    return _run("driver_node")


def task_node() -> int:
    return _run("task_node")


def sim_board_node() -> int:
    return _run("sim_board_node")


def recorder_node() -> int:
    return _run("recorder_node")


def phase_marker_node() -> int:
    return _run("phase_marker_node")
