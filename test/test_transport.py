"""Ports as users meet them: missing, held by another process, a stale simulated-board link."""

from __future__ import annotations

import errno
import os
import select
import signal
import subprocess
import sys
import tty
from pathlib import Path

import serial
from helpers import checkout_env, serial_client, sim_runner, start_board_process, wait_until

from octogripper_ros.link import LinkState, describe_open_error
from octogripper_ros.link.transport import LOCK_SUFFIX


def test_a_missing_port_lists_the_ports_present_and_recommends_by_id(tmp_path: Path) -> None:
    missing = str(tmp_path / "ttyUSB9")
    client = serial_client(missing, reconnect_period_s=0.1)
    client.start()
    try:
        wait_until(lambda: "does not exist" in client.state_message, 2.0, "the missing port")
        message = client.state_message
        assert missing in message and "ports present:" in message
        assert "/dev/serial/by-id/" in message
    finally:
        client.stop(vent=False)
    listed = describe_open_error(
        "/dev/ttyUSB0",
        FileNotFoundError(errno.ENOENT, "No such file"),
        ["/dev/serial/by-id/usb-octo_board-if00", "/dev/ttyACM0"],
    )
    assert "ports present: /dev/serial/by-id/usb-octo_board-if00, /dev/ttyACM0" in listed


def test_a_port_held_by_another_process_says_so() -> None:
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    holder = serial.Serial(path, exclusive=True)  # as another program would hold it
    client = serial_client(path, reconnect_period_s=0.1)
    client.start()
    try:
        wait_until(lambda: "in use" in client.state_message, 2.0, "the port in use")
        assert "in use by another process" in client.state_message and path in client.state_message
    finally:
        client.stop(vent=False)
        holder.close()
        os.close(master)
        os.close(slave)
    for err in (errno.EAGAIN, errno.EBUSY):
        assert "in use by another process" in describe_open_error(path, OSError(err, "x"))


def test_a_stale_simulated_board_link_never_leads_into_another_processs_pty(
    tmp_path: Path,
) -> None:
    link = tmp_path / "board"
    board = start_board_process(link, 15.0)
    board.send_signal(signal.SIGKILL)  # no clean-up: the link and its lock file stay behind
    board.wait(timeout=10)
    assert link.is_symlink() and Path(str(link) + LOCK_SUFFIX).exists()
    # The pty number is free again; say another program gets it (here: this test).
    master, slave = os.openpty()
    link.unlink()
    os.symlink(os.ttyname(slave), link)
    client = serial_client(str(link), reconnect_period_s=0.1)
    client.start()
    try:
        wait_until(lambda: "stale" in client.state_message, 2.0, "the stale link refused")
        assert client.state is LinkState.DISCONNECTED
        ready, _, _ = select.select([master], [], [], 0.3)
        assert not ready, "the driver wrote into another program's pty"
    finally:
        client.stop(vent=False)
        os.close(master)
        os.close(slave)


def test_a_live_board_process_link_is_used() -> None:
    with sim_runner() as runner:
        assert Path(str(runner.link_path) + LOCK_SUFFIX).exists()
        client = serial_client(str(runner.link_path))
        client.start()
        try:
            assert client.wait_connected(3.0)
        finally:
            client.stop()


def test_the_simulated_boards_temporary_directory_goes_with_it() -> None:
    runner = sim_runner().start()
    folder = runner.link_path.parent
    assert folder.is_dir()
    runner.stop()
    assert not folder.exists()
    # Not stopped at all: the directory still goes when the process ends.
    code = (
        "from octogripper_ros.sim.factory import SimSettings, board_runner\n"
        "r = board_runner(SimSettings()).start()\n"
        "print(r.link_path.parent, flush=True)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=checkout_env(), capture_output=True, text=True, timeout=60
    )
    left = Path(out.stdout.strip())
    assert out.returncode == 0 and left.name.startswith("octogripper_sim_"), out.stderr
    assert not left.exists()
