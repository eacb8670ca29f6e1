"""`<executable> --help` prints how to run it and exits 0, starting nothing (no node, no board)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from helpers import checkout_env

NODES = ["driver_node", "task_node", "sim_board_node", "recorder_node", "phase_marker_node"]


@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("node", NODES)
def test_help_prints_usage_and_starts_nothing(node: str, flag: str) -> None:
    done = subprocess.run(
        [sys.executable, "-m", f"octogripper_ros.nodes.{node}", flag],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith(f"usage: ros2 run octogripper_ros {node} [--ros-args"), lines
    assert "docs/ROS_NODES.md" in lines[-1]
    assert done.stderr == ""  # no log line: nothing was started


def test_help_among_ros_arguments_is_not_asked_for() -> None:
    # Only what stands outside --ros-args ... -- is the executable's own.
    from octogripper_ros.nodes.common import non_ros_arguments

    argv = ["driver_node", "--ros-args", "-p", "port:=sim", "--", "-h"]
    assert non_ros_arguments(argv) == ["-h"]
    assert non_ros_arguments(["driver_node", "--ros-args", "-p", "a:=1"]) == []


def test_hostile_ros_arguments_are_not_parsed_to_look_for_help() -> None:
    from octogripper_ros.nodes.common import non_ros_arguments

    hostile = ["driver_node", "--ros-args", "-p", "port:=" + "[" * 20000, "--params-file"]
    assert non_ros_arguments(hostile) == []
