"""A stop always vents, and says so: every way a driver process ends, watched on the wire.

SIGINT and SIGTERM at 1 kHz telemetry with the arm inflated, many times, a signal during the
start-up, a lifecycle shutdown and an exception in a callback: the board receives a VENT after
the cause and before the process has gone (the board's own watchdog sends nothing: a VENT on
the wire is the driver's), the log says whether the board confirmed it, and a signal ends the
process with exit status 0. Each driver runs as its own process, started the way its console
script starts it (nodes/entry.py), on a simulated board served by this process.
"""

from __future__ import annotations

import contextlib
import os
import random
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pytest
from helpers import checkout_env, sim_runner, wait_until
from lifecycle_helpers import change_state
from rclpy.node import Node
from ros_helpers import ros_context, spinning
from std_msgs.msg import Float64

from octogripper_ros.sim.pty_runner import PtyBoardRunner

pytestmark = pytest.mark.ros

DRIVER = "/octogripper_driver"
INFLATED_KPA = 150.0
# Signals sent by the 1 kHz test; OCTOGRIPPER_STOP_RUNS=50 for a longer hunt (docs/ROS_NODES.md).
RUNS = int(os.environ.get("OCTOGRIPPER_STOP_RUNS", "4"))
AS_ITS_EXECUTABLE = "import sys; from octogripper_ros.nodes.entry import driver_node; "
FAILING_DRIVER = """
import sys
from octogripper_ros.nodes.common import run_node
from octogripper_ros.nodes.driver_node import DriverNode

class FailingDriver(DriverNode):  # a bug in a callback, once the arm is inflated
    def __init__(self) -> None:
        super().__init__()
        self.create_timer(0.05, self._fail_when_inflated)

    def _fail_when_inflated(self) -> None:
        sample = self.hardware.last_sample("inflation") if self.hardware else None
        if sample is not None and sample.kpa > 140.0:
            raise RuntimeError("a bug in a callback")

sys.exit(run_node(FailingDriver))
"""


@dataclass
class Run:
    process: subprocess.Popen[str]
    runner: PtyBoardRunner

    def vented_since(self, t: float) -> bool:
        """A VENT reached the board after time.monotonic() `t`."""
        return any(
            b",VENT*" in data for when, data in list(self.runner.wire_log or []) if when >= t
        )

    def vented_after_inflating(self) -> bool:
        """A VENT reached the board after the first setpoint above zero."""
        wire = b"".join(data for _when, data in list(self.runner.wire_log or []))
        inflated = wire.find(b",INF,1")  # the ramp's first steps: 1x.x kPa and up
        return inflated >= 0 and wire.find(b",VENT*", inflated) > 0

    def end(self, timeout: float = 15.0) -> tuple[int, str]:
        _out, err = self.process.communicate(timeout=timeout)
        return self.process.returncode, err


@contextmanager
def driver_process(tmp_path: Path, code: str = "", *params: str) -> Iterator[Run]:
    """A driver process on a simulated board at 1 kHz telemetry, its board's wire logged."""
    link = tmp_path / "board"
    runner = sim_runner(scene="empty", link_path=str(link)).start()
    runner.wire_log = []
    code = code or AS_ITS_EXECUTABLE + "sys.exit(driver_node())"
    ros_args = [f"port:={link}", "publish_rate_hz:=1000.0", *params]
    command = [sys.executable, "-c", code, "--ros-args"]
    for param in ros_args:
        command += ["-p", param]
    process = subprocess.Popen(
        command, env=checkout_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    try:
        yield Run(process, runner)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate(timeout=5)
        runner.stop()


def inflate(user: Node, run: Run, until_it_ends: bool = False) -> None:
    """Setpoints until the driver, once active, has the board at INFLATED_KPA (or, with
    `until_it_ends`, until the process ends)."""
    publisher = user.create_publisher(Float64, "inflation_setpoint", 10)
    deadline = time.monotonic() + 30.0
    while run.runner.board.world.inflation.pressure_kpa < INFLATED_KPA - 5.0 or until_it_ends:
        assert time.monotonic() < deadline, "the driver never inflated the board"
        if until_it_ends and run.process.poll() is not None:
            break
        assert run.process.poll() is None, run.end()[1]
        publisher.publish(Float64(data=INFLATED_KPA * 1000.0))
        time.sleep(0.05)  # a user's setpoint stream; the loop waits for the board's pressure
    user.destroy_publisher(publisher)


@contextmanager
def user_node() -> Iterator[Node]:
    with ros_context() as context:
        user = Node("stopper", context=context)
        try:
            with spinning(context, user):
                yield user
        finally:
            user.destroy_node()


def test_sigint_and_sigterm_at_1_khz_vent_on_the_wire_and_exit_0(tmp_path: Path) -> None:
    # The red team's find: in 1 of ~40 Ctrl-Cs the link thread died publishing on a context
    # rclpy had shut down under it, no VENT went out, 150 kPa stayed until the board's own
    # watchdog; 7 of 38 stops ended with exit code -2 (a KeyboardInterrupt in the clean-up).
    chance = random.Random(17)
    with user_node() as user:
        for i in range(RUNS):
            signum = signal.SIGINT if i % 3 != 2 else signal.SIGTERM
            with driver_process(tmp_path / str(i)) as run:
                inflate(user, run)
                time.sleep(chance.uniform(0.0, 0.2))  # anywhere in the 1 kHz stream
                sent = time.monotonic()
                run.process.send_signal(signum)
                status, err = run.end()
                assert status == 0, err
                assert "Traceback" not in err, err
                assert run.vented_since(sent), f"run {i}: no VENT after {signum.name}"
                assert f"stopping on {signum.name}: vented (the board confirmed)" in err, err
                wait_until(lambda r=run: r.runner.board.inflation_setpoint_kpa == 0.0, 1.0, "0")


def test_signals_repeated_while_it_stops_are_repeats_to_the_very_end(tmp_path: Path) -> None:
    # The red team's find: SIGINT, then SIGTERM 20-50 ms later, vented but ended 143 (killed by
    # the second signal once the handlers were given back, in the DDS and interpreter teardown).
    with user_node() as user, driver_process(tmp_path) as run:
        inflate(user, run)
        sent = time.monotonic()
        run.process.send_signal(signal.SIGINT)
        while run.process.poll() is None:  # SIGTERM every 5 ms until the process has gone
            with contextlib.suppress(ProcessLookupError):
                run.process.send_signal(signal.SIGTERM)
            time.sleep(0.005)
        status, err = run.end()
        assert status == 0, err
        assert run.vented_since(sent), err
        # Which of the two the stop names is the kernel's order of delivery.
        assert re.search(r"stopping on SIG(INT|TERM): vented \(the board confirmed\)", err), err


def signals_taken(pid: int) -> bool:
    """The process catches SIGTERM: the package's code has taken the signals over (Python
    itself catches only SIGINT; what runs before is the interpreter's own start-up)."""
    with open(f"/proc/{pid}/status", encoding="ascii") as status:
        caught = next(line for line in status if line.startswith("SigCgt:"))
    return bool(int(caught.split()[1], 16) & (1 << (signal.SIGTERM - 1)))


def test_a_signal_during_the_start_up_ends_it_with_status_0(tmp_path: Path) -> None:
    # Before the node exists (rclpy and the rest still importing) and while it configures.
    for i, delay in enumerate((0.0, 1.0)):
        with driver_process(tmp_path / str(i)) as run:
            wait_until(lambda r=run: signals_taken(r.process.pid), 30.0, "the signals taken")
            time.sleep(delay)  # the moment of the Ctrl-C is what this test varies
            sent = time.monotonic()
            run.process.send_signal(signal.SIGINT)
            status, err = run.end()
            assert status == 0 and "Traceback" not in err, err
            if "stopping on SIGINT" in err and "not vented" not in err:
                assert run.vented_since(sent), err


def test_a_lifecycle_shutdown_vents_on_the_wire_and_says_so(tmp_path: Path) -> None:
    with user_node() as user, driver_process(tmp_path) as run:
        inflate(user, run)
        sent = time.monotonic()
        assert change_state(user, DRIVER, "shutdown")
        status, err = run.end()
        assert status == 0 and "Traceback" not in err, err
        assert run.vented_since(sent)
        assert "shut down: vented (the board confirmed), port closed" in err, err


def test_an_exception_in_a_callback_vents_before_it_is_reported(tmp_path: Path) -> None:
    with user_node() as user, driver_process(tmp_path, FAILING_DRIVER) as run:
        inflate(user, run, until_it_ends=True)
        status, err = run.end()
        assert status == 1 and "RuntimeError: a bug in a callback" in err, err
        assert run.vented_after_inflating()
        assert "stopping on an exception: vented (the board confirmed)" in err, err
        assert err.index("stopping on an exception") < err.index("Traceback")
