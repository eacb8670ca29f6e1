"""Boards under test behind a real pty, and a host that talks to them through pyserial.

Two boards: the simulated board (octogripper_ros.sim, in a thread of this process) and the
reference firmware on an emulated ATmega2560 (octogripper_ros.emulated, its own process). Both
reboot on demand: the firmware by its MCU's reset, the simulated board by a fresh SimBoard
whose clock starts at its boot as a firmware's does.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TypeVar

import serial

from octogripper_ros.emulated import EmulatedBoard
from octogripper_ros.link import wire as p
from octogripper_ros.sim.board import SimBoard
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.pty_runner import PtyBoardRunner
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import SensorParams, SimWorld

GRIPPER = "alpha_4_5"
SCENE = "empty"
NOISE_KPA = 0.3


class BootedSimBoard:
    """A SimBoard whose board time counts from its own boot; `reboot` starts a fresh one (and
    a fresh rig: the simulated board cannot keep its pneumatics over a restart)."""

    def __init__(self, scene: str = SCENE) -> None:
        self._lock = threading.Lock()
        self.scene = scene
        self.reboot()

    def reboot(self) -> None:
        world = SimWorld(
            gripper_params(GRIPPER),
            load_scene(self.scene),
            inflation_sensor=SensorParams(noise_kpa=NOISE_KPA, seed=1),
            vacuum_sensor=SensorParams(noise_kpa=NOISE_KPA, seed=2),
        )
        with self._lock:
            self._board, self._boot = SimBoard(world), time.monotonic()

    def receive(self, data: bytes, now: float) -> None:
        with self._lock:
            self._board.receive(data, now - self._boot)

    def tick(self, now: float) -> bytes:
        with self._lock:
            return self._board.tick(now - self._boot)

    def next_deadline(self, now: float) -> float:
        with self._lock:
            return self._board.next_deadline(now - self._boot) + self._boot


class BoardUnderTest:
    name: str
    link_path: str

    def reboot(self) -> None:
        raise NotImplementedError

    def answers_dropped(self) -> int:
        """Answers the board dropped for want of room to send them, since its boot."""
        raise NotImplementedError

    def stop(self) -> None:
        raise NotImplementedError


class SimUnderTest(BoardUnderTest):
    name = "sim"

    def __init__(self, scene: str = SCENE) -> None:
        self.board = BootedSimBoard(scene)
        self.runner = PtyBoardRunner(self.board).start()  # type: ignore[arg-type]
        self.link_path = str(self.runner.link_path)

    def reboot(self) -> None:
        self.board.reboot()

    def answers_dropped(self) -> int:
        return 0  # the simulated board has no transmit ring to fill: it answers every frame

    def stop(self) -> None:
        self.runner.stop()


class FirmwareUnderTest(BoardUnderTest):
    name = "firmware"

    def __init__(self, output: str = "valves", scene: str = SCENE) -> None:
        self.board = EmulatedBoard(
            scene=scene, gripper=GRIPPER, noise_kpa=NOISE_KPA, seed=1, output=output
        ).start()
        self.link_path = str(self.board.link_path)

    def reboot(self) -> None:
        self.board.reset()

    def answers_dropped(self) -> int:
        return self.board.answers_dropped()

    def rig(self, command: str) -> None:
        self.board.rig(command)

    def stop(self) -> None:
        self.board.stop()


@dataclass(frozen=True)
class Reading:
    """A TEL frame of a board carrying both lines (so both pressures are numbers)."""

    seq: int
    board_time_ms: int
    inflation_kpa: float
    vacuum_kpa: float
    status: p.Status
    faults: p.Fault

    @classmethod
    def of(cls, frame: p.Frame) -> Reading:
        t = p.Telemetry.from_frame(frame)
        assert t.inflation_kpa is not None and t.vacuum_kpa is not None, "a line is missing"
        return cls(t.seq, t.board_time_ms, t.inflation_kpa, t.vacuum_kpa, t.status, t.faults)


@dataclass(frozen=True)
class Received:
    frame: p.Frame
    wall: float  # time.monotonic() at decode


@dataclass(frozen=True)
class BoardClock:
    board_ms: int
    wall: float  # time.monotonic() when its frame was decoded


class WireHost:
    """Requests one at a time, as the driver does; every frame the board sends is kept."""

    def __init__(self, link_path: str) -> None:
        self.port = serial.Serial(link_path, 115200, timeout=0.01)
        self.decoder = p.FrameDecoder()
        self.seq = 0
        self._cond = threading.Condition()
        self.frames: list[Received] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.port.close()

    def stop_reading(self, seconds: float) -> None:
        """Read nothing for `seconds` (a host that stalls), then read on from where the port
        left off."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        time.sleep(seconds)
        self._stop.clear()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while not self._stop.is_set():
            data = self.port.read(4096)
            if not data:
                continue
            now = time.monotonic()
            with self._cond:
                self.frames += [Received(f, now) for f in self.decoder.feed(data)]
                self._cond.notify_all()

    # --- sending ---------------------------------------------------------------------------

    def send(self, kind: str, *fields: str) -> int:
        self.seq = p.next_seq(self.seq)
        self.port.write(p.encode(p.Frame(self.seq, kind, fields)))
        return self.seq

    def write(self, data: bytes) -> None:
        self.port.write(data)

    def flood(self, kind: str, seconds: float, baud: int = 115200) -> list[int]:
        """Requests back to back, as many as `seconds` of the line at `baud` 8N1 carry, in one
        write (the pty takes them at once; an emulated board's UART at its byte time)."""
        seqs, data = [], bytearray()
        while len(data) < seconds * baud / 10:
            self.seq = p.next_seq(self.seq)
            seqs.append(self.seq)
            data += p.encode(p.Frame(self.seq, kind))
        self.port.write(data)
        return seqs

    def request(self, kind: str, *fields: str, timeout: float = 1.0, tries: int = 3) -> p.Frame:
        """Send, wait for the answer, and send again under a new seq if none came, as the
        driver does: a board drops an answer it has no room to send (PROTOCOL.md section 9),
        which a stalled machine's burst of queued heartbeats can cause."""
        for attempt in range(tries):
            mark = self.mark()
            seq = self.send(kind, *fields)
            try:
                return self.wait_answer(seq, timeout, mark).frame
            except AssertionError:
                if attempt == tries - 1:
                    raise
        raise AssertionError("unreachable")

    def wait_answer(self, seq: int, timeout: float = 1.0, start: int = -1) -> Received:
        """The answer to request `seq`, among the frames from `start` on (a mark)."""
        return self.wait_for(
            lambda r: r.frame.kind in ("OK", "ERR") and r.frame.seq == seq,
            timeout,
            f"the answer to request {seq}",
            start,
        )

    def heartbeat_for(self, seconds: float, period: float = 0.1) -> None:
        """Keep the host alive for `seconds` of wall time and, while the board streams, of the
        board's own clock too: an emulated board falls behind the wall when the machine is
        loaded."""
        start, mark = self.latest_tel(), self.mark()
        end = time.monotonic() + seconds
        give_up = end + 10.0 * seconds + 1.0
        last_hb = -math.inf
        while True:
            now, latest = time.monotonic(), self.latest_tel()
            behind = False
            # Streaming: two TEL since the call began (RATE 0 lets at most one more through).
            # Not "a TEL in the last 0.25 s": a loaded machine starves the emulation (or this
            # reader) for longer, and the board's clock then lags the wall by that much.
            if start is not None and latest is not None and self._tels_since(mark, 2):
                # (a clock that went back is a reboot: wall time only, as before the boot)
                behind = 0 <= latest.board_ms - start.board_ms < seconds * 1e3
            if now >= end and not behind:
                return
            if now > give_up:
                raise AssertionError(f"the board's clock fell behind: {start} -> {latest}")
            if now - last_hb >= period or now < end:
                # One HB a period, also while waiting for the board's clock: a burst of them
                # queued behind a stalled emulation would come back as a burst of answers.
                self.send("HB")
                last_hb = now
            time.sleep(min(period, end - now) if now < end else min(period, 0.01))

    def _tels_since(self, mark: int, n: int) -> bool:
        """At least `n` TEL frames arrived since `mark`."""
        with self._cond:
            found = 0
            for received in self.frames[mark:]:
                found += received.frame.kind == "TEL"
                if found >= n:
                    return True
        return False

    def heartbeat_until(
        self, predicate: Callable[[Reading], object], timeout: float, what: str
    ) -> Reading:
        """Heartbeats (every 0.1 s) until a TEL satisfies the predicate; the board's event, not
        a window of time, ends it."""
        deadline = time.monotonic() + timeout
        mark = self.mark()
        while True:
            self.send("HB")
            try:
                return self.wait_telemetry(predicate, 0.1, what, mark)
            except AssertionError:
                if time.monotonic() > deadline:
                    raise AssertionError(
                        f"timed out after {timeout:.1f} s waiting for {what}"
                    ) from None

    def latest_tel(self) -> BoardClock | None:
        """The board clock of the newest telemetry frame, and when it came (None before one)."""
        with self._cond:
            for received in reversed(self.frames):
                if received.frame.kind == "TEL":
                    board_ms = p.Telemetry.from_frame(received.frame).board_time_ms
                    return BoardClock(board_ms, received.wall)
        return None

    # --- receiving -------------------------------------------------------------------------

    def mark(self) -> int:
        with self._cond:
            return len(self.frames)

    def since(self, mark: int) -> list[Received]:
        with self._cond:
            return self.frames[mark:]

    def telemetry_since(self, mark: int) -> list[Reading]:
        return [Reading.of(r.frame) for r in self.since(mark) if r.frame.kind == "TEL"]

    def wait_for(
        self, predicate: Callable[[Received], object], timeout: float, what: str, start: int = -1
    ) -> Received:
        """The first frame from `start` on (default: from now) that satisfies the predicate."""
        deadline = time.monotonic() + timeout
        with self._cond:
            index = len(self.frames) if start < 0 else start
            while True:
                while index < len(self.frames):
                    if predicate(self.frames[index]):
                        return self.frames[index]
                    index += 1
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"timed out after {timeout:.1f} s waiting for {what}")
                self._cond.wait(left)

    def wait_telemetry(
        self, predicate: Callable[[Reading], object], timeout: float, what: str, start: int = -1
    ) -> Reading:
        """The first TEL from `start` on (default: from now) for which the predicate is true."""
        found = self.wait_for(
            lambda r: r.frame.kind == "TEL" and bool(predicate(Reading.of(r.frame))),
            timeout,
            what,
            start,
        )
        return Reading.of(found.frame)

    def latest_telemetry(self) -> Reading:
        return self.wait_telemetry(lambda _t: True, 1.0, "telemetry")


BoardT = TypeVar("BoardT", bound=BoardUnderTest)


@contextmanager
def wired(board: BoardT) -> Iterator[tuple[BoardT, WireHost]]:
    """The board with a host on its link; both stopped on the way out."""
    host = WireHost(board.link_path)
    try:
        yield board, host
    finally:
        host.close()
        board.stop()


def fresh_start(board: BoardUnderTest, host: WireHost) -> Received:
    """Reboot the board and wait for it to stream from a vented rig, as from power-up. Returns
    the new boot's first telemetry frame seen."""
    board.reboot()
    rebooted = time.monotonic()
    # Deadlines, not windows: a loaded machine (load 20 on the 2 cores) starves the emulated
    # MCU's boot past 5 s of wall time.
    first = host.wait_for(
        lambda r: r.wall >= rebooted and r.frame.kind == "TEL" and r.frame.seq <= 2,
        20.0,
        "telemetry from the new boot",
        start=0,
    )
    host.wait_telemetry(
        lambda t: abs(t.inflation_kpa) < 2.0 and abs(t.vacuum_kpa) < 2.0,
        20.0,
        "a vented rig",
    )
    return first
