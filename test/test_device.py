"""LinkClient against the simulated board over a real pseudo-terminal."""

import errno
import os
import threading
from collections.abc import Iterator
from typing import Any

import pytest
from helpers import serial_client, sim_runner, wait_until

from octogripper_ros.link import (
    BoardLimits,
    LinkClient,
    LinkSettings,
    LinkState,
    NoAnswer,
    RequestRefused,
    SerialTransport,
    describe_open_error,
)
from octogripper_ros.link import wire as p
from octogripper_ros.sim.pty_runner import PtyBoardRunner


@pytest.fixture
def runner() -> Iterator[PtyBoardRunner]:
    with sim_runner() as r:
        yield r


def connect(port: str, **kwargs: Any) -> LinkClient:
    client = serial_client(port, **kwargs)
    client.start()
    return client


def test_connects_identifies_and_streams_telemetry(runner: PtyBoardRunner) -> None:
    received: list[p.Telemetry] = []
    client = serial_client(str(runner.link_path), lambda tel, _t: received.append(tel))
    client.start()
    try:
        assert client.wait_connected(3.0)
        assert client.identity is not None and client.identity.lines == {"INF", "VAC"}
        wait_until(lambda: len(received) >= 20, 2.0, "telemetry")
        assert client.set_vacuum(-80.0).result(2.0) == -80.0
        wait_until(
            lambda: (v := received[-1].vacuum_kpa) is not None and v < -40.0,
            2.0,
            "vacuum pull-down",
        )
    finally:
        client.stop()


def test_refusal_is_reported_and_changes_nothing(runner: PtyBoardRunner) -> None:
    client = connect(str(runner.link_path))
    try:
        assert client.wait_connected(3.0)
        client.set_inflation(50.0).result(2.0)
        with pytest.raises(RequestRefused, match="hard cap") as info:
            client.set_inflation(350.0).result(2.0)
        assert info.value.code == "RANGE"
        assert runner.board.inflation_setpoint_kpa == 50.0
    finally:
        client.stop()


def test_missing_port_is_named_then_connects_when_it_appears(tmp_path: object) -> None:
    link = os.path.join(str(tmp_path), "board")
    client = connect(link, reconnect_period_s=0.1)
    try:
        wait_until(lambda: "does not exist" in client.state_message, 2.0, "missing-port message")
        assert link in client.state_message
        with sim_runner(link_path=link):
            assert client.wait_connected(3.0)
    finally:
        client.stop(vent=False)


def test_permission_denied_message_says_dialout() -> None:
    message = describe_open_error("/dev/ttyUSB0", OSError(errno.EACCES, "Permission denied"))
    assert "dialout" in message and "/dev/ttyUSB0" in message


def test_silent_device_is_reported_as_no_answer() -> None:
    master, slave = os.openpty()  # a port with nothing behind it
    try:
        client = connect(os.ttyname(slave), ack_timeout_s=0.05, retries=1, reconnect_period_s=0.1)
        wait_until(lambda: "no answer" in client.state_message, 3.0, "no-answer message")
        assert "baud" in client.state_message
        client.stop(vent=False)
    finally:
        os.close(master)
        os.close(slave)


def test_wrong_device_is_refused_with_its_identity(runner: PtyBoardRunner) -> None:
    runner.board.faults_injected.identity_model = "gps-receiver"
    client = connect(str(runner.link_path), reconnect_period_s=0.1)
    try:
        wait_until(lambda: "gps-receiver" in client.state_message, 3.0, "wrong-device message")
        assert client.state is not LinkState.CONNECTED
    finally:
        client.stop(vent=False)


def test_reconnects_after_cut_and_never_replays_the_old_setpoint(runner: PtyBoardRunner) -> None:
    states: list[LinkState] = []
    client = serial_client(
        str(runner.link_path), on_state=lambda s, _m: states.append(s), reconnect_period_s=0.1
    )
    client.start()
    try:
        assert client.wait_connected(3.0)
        client.set_inflation(120.0).result(2.0)
        runner.cut_link()
        wait_until(lambda: client.state is LinkState.DISCONNECTED, 2.0, "link loss noticed")
        with pytest.raises(Exception, match="link is"):
            client.set_inflation(130.0).result(0.0)  # refused at once, never to arrive later
        wait_until(lambda: p.Fault.WATCHDOG in runner.board.faults, 2.0, "board watchdog")
        runner.board.request_log.clear()
        runner.restore_link()
        assert client.wait_connected(3.0)
        assert "WATCHDOG" in client.state_message  # the trip is reported, then cleared
        assert client.stats.connects == 2
        assert runner.board.inflation_setpoint_kpa == 0.0
        assert "INF" not in runner.board.request_log
        assert list(runner.board.request_log)[:4] == ["ID", "VENT", "LIM", "CLR"]
    finally:
        client.stop()


def test_watchdog_vents_when_heartbeats_stop(runner: PtyBoardRunner) -> None:
    client = connect(str(runner.link_path))
    assert client.wait_connected(3.0)
    client.set_inflation(150.0).result(2.0)
    client.set_vacuum(-80.0).result(2.0)
    wait_until(lambda: runner.board.world.inflation.pressure_kpa > 100, 2.0, "inflation")
    client.stop(vent=False)  # the host dies without venting
    wait_until(lambda: p.Fault.WATCHDOG in runner.board.faults, 2.0, "watchdog trip")
    wait_until(lambda: runner.board.world.inflation.pressure_kpa < 5.0, 2.0, "inflation vented")
    assert runner.board.world.vacuum.level_kpa == 0.0


def test_frozen_board_is_detected_and_recovered(runner: PtyBoardRunner) -> None:
    client = connect(str(runner.link_path), ack_timeout_s=0.05, retries=1, reconnect_period_s=0.1)
    try:
        assert client.wait_connected(3.0)
        runner.board.faults_injected.frozen = True
        wait_until(lambda: client.state is not LinkState.CONNECTED, 2.0, "freeze noticed")
        assert "stopped answering" in client.stats.last_error
        runner.board.faults_injected.frozen = False
        assert client.wait_connected(3.0)
    finally:
        client.stop()


def test_late_answers_are_stale_and_not_acted_on(runner: PtyBoardRunner) -> None:
    client = connect(str(runner.link_path), ack_timeout_s=0.1, retries=1)
    try:
        assert client.wait_connected(3.0)
        runner.board.faults_injected.response_delay_s = 0.15
        with pytest.raises(NoAnswer):
            client.set_inflation(40.0).result(2.0)
        wait_until(lambda: client.stats.stale_frames >= 1, 2.0, "stale answer counted")
        assert client.stats.retries >= 1
    finally:
        runner.board.faults_injected.response_delay_s = 0.0
        client.stop(vent=False)


def test_corrupted_bytes_are_rejected_and_the_link_survives(runner: PtyBoardRunner) -> None:
    runner.board.faults_injected.corrupt_every = 4
    client = connect(str(runner.link_path), retries=4)
    try:
        assert client.wait_connected(5.0)
        for value in (10.0, 20.0, 30.0):
            assert client.set_inflation(value).result(5.0) == value
        wait_until(lambda: client.decoder_stats.rejected_checksum > 5, 3.0, "rejections")
        assert client.state is LinkState.CONNECTED
    finally:
        client.stop()


def test_no_telemetry_reaches_the_user_before_the_handshake_is_done(
    runner: PtyBoardRunner,
) -> None:
    runner.board.faults_injected.response_delay_s = 0.05  # a slow handshake; TEL keeps flowing
    states: list[LinkState] = []
    client = serial_client(str(runner.link_path))
    client.on_telemetry = lambda _tel, _t: states.append(client.state)
    client.start()
    try:
        assert client.wait_connected(5.0)
        wait_until(lambda: len(states) > 5, 2.0, "telemetry after connect")
        assert client.stats.telemetry_frames > len(states)  # some arrived during the handshake
        assert set(states) == {LinkState.CONNECTED}
    finally:
        runner.board.faults_injected.response_delay_s = 0.0
        client.stop()


def vent_on_the_wire(runner: PtyBoardRunner) -> bool:
    return b",VENT*" in b"".join(data for _t, data in list(runner.wire_log or []))


def test_a_listener_that_raises_is_counted_and_the_last_vent_still_goes_out(
    runner: PtyBoardRunner,
) -> None:
    # rclpy's context gone under a publishing listener (RCLError) killed the link thread at
    # Ctrl-C, and stop()'s VENT with it: the board stayed inflated until its own watchdog.
    def publish_on_a_dead_context(_tel: p.Telemetry, _t: float) -> None:
        raise RuntimeError("Failed to publish: publisher's context is invalid")

    client = connect(str(runner.link_path), on_telemetry=publish_on_a_dead_context)
    try:
        assert client.wait_connected(3.0)
        assert client.set_inflation(80.0).result(2.0) == 80.0
        wait_until(lambda: client.stats.callback_errors >= 5, 2.0, "listener errors")
        assert "telemetry callback: RuntimeError: Failed to publish" in (
            client.stats.last_callback_error
        )
        runner.wire_log = []
    finally:
        client.stop(vent=True)
    wait_until(lambda: vent_on_the_wire(runner), 2.0, "the VENT on the wire")
    wait_until(lambda: runner.board.inflation_setpoint_kpa == 0.0, 2.0, "vented")


class FailingReads:
    """A serial transport whose reads raise something no link expects, once told to: the
    link thread dies of it (a bug, a library's surprise), with the port still open."""

    def __init__(self, port: str) -> None:
        self.inner = SerialTransport(port, 115200)
        self.name = port
        self.failing = False
        self.failed = threading.Event()

    def open(self) -> None:
        self.inner.open()

    def close(self) -> None:
        self.inner.close()

    def read(self, timeout: float) -> bytes:
        if self.failing:
            self.failed.set()
            raise RuntimeError("a surprise in the I/O thread")
        return self.inner.read(timeout)

    def write(self, data: bytes) -> None:
        self.inner.write(data)

    def wake(self) -> None:
        self.inner.wake()


@pytest.mark.filterwarnings("ignore::pytest.PytestUnhandledThreadExceptionWarning")  # on purpose
def test_stop_writes_the_vent_itself_when_the_link_thread_has_died(
    runner: PtyBoardRunner,
) -> None:
    transport = FailingReads(str(runner.link_path))
    client = LinkClient(transport, LinkSettings(), BoardLimits())
    client.start()
    assert client.wait_connected(3.0)
    assert client.set_inflation(60.0).result(2.0) == 60.0
    transport.failing = True
    assert transport.failed.wait(2.0)  # the thread is gone, the link still says connected
    runner.wire_log = []
    client.stop(vent=True)
    wait_until(lambda: vent_on_the_wire(runner), 2.0, "the VENT on the wire")
    wait_until(lambda: runner.board.inflation_setpoint_kpa == 0.0, 2.0, "vented")
