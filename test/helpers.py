"""Shared test helpers: waiting on conditions and building simulated boards."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from octogripper_ros.link import (
    BoardLimits,
    LinkClient,
    LinkSettings,
    SerialTransport,
    StateCallback,
    TelemetryCallback,
)
from octogripper_ros.sim.factory import BOTH_LINES, SimSettings, board_runner
from octogripper_ros.sim.pty_runner import PtyBoardRunner

T = TypeVar("T")
ROOT = Path(__file__).resolve().parents[1]


def known(value: T | None) -> T:
    """`value`, which the test knows is there by now (the test fails here if it is None)."""
    assert value is not None
    return value


def wait_until(predicate: Callable[..., object], timeout: float, what: str = "condition") -> None:
    """Poll a condition until it is truthy; fail with its name if it does not come true in time.

    Called without arguments: a lambda may bind loop variables as defaults."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:.1f} s waiting for {what}")
        time.sleep(0.005)


def checkout_env() -> dict[str, str]:
    """The environment for a child process that imports this checkout's package."""
    return dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")


def start_board_process(link: Path, timeout_s: float) -> subprocess.Popen[bytes]:
    """The simulated board as a process of its own (`python -m octogripper_ros.sim`), once its
    pty has appeared at `link`."""
    board = subprocess.Popen(
        [sys.executable, "-m", "octogripper_ros.sim", "--link", str(link)],
        env=checkout_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wait_until(lambda: link.exists(), timeout_s, "the board's pty")
    return board


def sim_runner(
    scene: str = "sheet", lines: frozenset[str] = BOTH_LINES, link_path: str | None = None
) -> PtyBoardRunner:
    """A simulated board behind a pty, built the way the driver builds one (not started)."""
    return board_runner(SimSettings(scene=scene), lines, link_path)


def serial_client(
    port: str,
    on_telemetry: TelemetryCallback | None = None,
    on_state: StateCallback | None = None,
    **settings: Any,
) -> LinkClient:
    """A LinkClient on a serial port (or pty), not started; `settings` are LinkSettings."""
    link = LinkSettings(**settings)
    return LinkClient(
        SerialTransport(port, link.baud),
        link,
        BoardLimits(),
        on_telemetry=on_telemetry,
        on_state=on_state,
    )
