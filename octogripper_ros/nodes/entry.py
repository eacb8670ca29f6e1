"""The package's executables (setup.py console scripts, so `ros2 run` and launch files).

Each takes SIGINT and SIGTERM over (nodes/stop_signals.py) before it imports rclpy and the rest,
which takes a second or two: a Ctrl-C at any moment, a launch stopped right after it started
included, ends the process the orderly way with exit status 0, never with a KeyboardInterrupt
traceback and the signal's status.
"""

from __future__ import annotations

from .stop_signals import StopSignals


def driver_node() -> int:
    StopSignals.install()
    from .driver_node import main

    return main()


def task_node() -> int:
    StopSignals.install()
    from .task_node import main

    return main()


def sim_board_node() -> int:
    StopSignals.install()
    from .sim_board_node import main

    return main()


def recorder_node() -> int:
    StopSignals.install()
    from .recorder_node import main

    return main()


def phase_marker_node() -> int:
    StopSignals.install()
    from .phase_marker_node import main

    return main()
