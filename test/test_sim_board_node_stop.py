"""A launch's Ctrl-C reaches sim_board_node and driver_node at once (sim.launch.py): the board
serves on until the driver has vented, so the stop is confirmed, not 'link lost ... not vented'
with an ERROR in every planned stop (a new ROS user's find)."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import checkout_env, wait_until

pytestmark = pytest.mark.ros


def node(name: str, log: Path, *params: str) -> subprocess.Popen[bytes]:
    code = f"import sys; from octogripper_ros.nodes.entry import {name}; sys.exit({name}())"
    command = [sys.executable, "-c", code, "--ros-args"]
    for param in params:
        command += ["-p", param]
    with log.open("wb") as stderr:
        return subprocess.Popen(
            command, env=checkout_env(), stdout=subprocess.DEVNULL, stderr=stderr
        )


def test_a_stop_of_board_and_driver_together_is_vented_and_confirmed(tmp_path: Path) -> None:
    link = tmp_path / "launch_1" / "board"
    board_log, driver_log = tmp_path / "board.log", tmp_path / "driver.log"
    board = node("sim_board_node", board_log, f"link_path:={link}", "scene:=empty")
    wait_until(lambda: link.exists() or board.poll() is not None, 60.0, "the board's pty")
    driver = node("driver_node", driver_log, f"port:={link}")
    try:
        wait_until(
            lambda: "connected to" in driver_log.read_text() or driver.poll() is not None,
            60.0,
            "the driver connected",
        )
        for process in (board, driver):  # as launch does: every process at once
            process.send_signal(signal.SIGINT)
        assert driver.wait(30) == 0 and board.wait(30) == 0, board_log.read_text()
        log = driver_log.read_text()
        assert "vented (the board confirmed)" in log, log
        assert "lost" not in log and "[ERROR]" not in log, log
        assert not (tmp_path / "launch_1").exists()  # the board's files and directory went
    finally:
        for process in (board, driver):
            if process.poll() is None:
                process.kill()
                process.wait(5)
