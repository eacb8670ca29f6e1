"""A pty tap between a board and a host: what reaches the board, as the wire carried it.

`WireTap(board_path, link_path)` opens the board's pty (the simulated board's or the emulated
firmware's link) and offers a pty of its own at `link_path` for the host (the driver's `port`).
It forwards bytes both ways and decodes every frame the host sends, with its arrival time; it
can cut the cable (the host's port disappears) and plug it back (a fresh pty at the same path).
The verdict of the tests that use it never comes from the driver's own bookkeeping.
"""

from __future__ import annotations

import contextlib
import os
import select
import threading
import time
import tty
from pathlib import Path

from octogripper_ros.link import wire as p

READ_CHUNK = 4096
ALWAYS = {p.Kind.VENT, p.Kind.SET_LIMITS, p.Kind.HEARTBEAT}
HANDSHAKE_ONLY = {p.Kind.CLEAR_FAULTS, p.Kind.SET_RATE}  # the engine's own, after an ID
SETPOINTS = {p.Kind.SET_INFLATION, p.Kind.SET_VACUUM}


def commands(frames: list[p.Frame], zero_setpoints: bool = True) -> list[str]:
    """The frames among `frames` (host to board) that command the board: anything but VENT,
    LIM, heartbeats, a handshake (ID, then its VENT, LIM, CLR, RATE) and, with
    `zero_setpoints`, a setpoint of zero.

    A zero setpoint is a vent of one line; one issued before the driver stopped commanding may
    still follow its VENT (the link resends a request a VENT interrupted, and zero is the
    vent's own direction, so the VENT does not void it). Once what was queued has drained,
    not even that may come (`zero_setpoints=False`)."""
    found, handshake = [], False
    # After the handshake's RATE a maximum lowered while it ran is sent as LIM, then RATE again
    # (link/handshake.py): that RATE is still the handshake's own, a RATE without a LIM is not.
    resent_lim: bool | None = None  # None: no handshake just ended
    for frame in frames:
        kind = frame.kind
        if kind == p.Kind.IDENTIFY:
            handshake, resent_lim = True, None
        elif kind in HANDSHAKE_ONLY and handshake:
            handshake = kind != p.Kind.SET_RATE  # RATE ends it
            resent_lim = None if handshake else False
        elif kind == p.Kind.SET_LIMITS and resent_lim is not None:
            resent_lim = True
        elif kind == p.Kind.SET_RATE and resent_lim:
            resent_lim = False
        elif zero_setpoints and kind in SETPOINTS and frame.fields in (("0.0",), ("-0.0",)):
            continue
        elif kind not in ALWAYS:
            resent_lim = None
            found.append(p.encode(frame).decode().strip())
    return found


class WireTap:
    def __init__(self, board_path: str | Path, link_path: str | Path) -> None:
        self.link_path = Path(link_path)
        self._board = os.open(board_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        tty.setraw(self._board)
        self._lock = threading.Lock()
        self._frames: list[tuple[float, p.Frame]] = []
        self._decoder, self._board_decoder = p.FrameDecoder(), p.FrameDecoder()
        self._inflation: list[tuple[float, float]] = []  # (time, kPa) of the board's TEL
        self._answers: list[p.Frame] = []  # the board's OK and ERR frames
        self._host: tuple[int, int] | None = None  # (master, slave) while plugged in
        self._stop = threading.Event()
        self._idle = threading.Condition()
        self._idle_passes = 0  # loop passes with nothing from the host to read
        self.plug()
        self._thread = threading.Thread(target=self._run, name="wire tap", daemon=True)
        self._thread.start()

    # --- what the board received --------------------------------------------------------------

    def frames(self, since: int = 0) -> list[p.Frame]:
        """The host's frames from the `since`-th on (heartbeats included)."""
        with self._lock:
            return [frame for _t, frame in self._frames[since:]]

    def mark(self) -> int:
        """Where the next frame will be: `frames(mark)` is what came after this call."""
        with self._lock:
            return len(self._frames)

    def caught_up_mark(self, timeout: float = 10.0) -> int:
        """`mark()` once the tap has read everything the host wrote before this call: a loaded
        machine can leave a frame written before a port closed unread in the pty, which would
        count as sent after the mark. (Two passes of the tap's loop that found nothing to read
        from the host.)"""
        with self._idle:
            target = self._idle_passes + 2
            if not self._idle.wait_for(lambda: self._idle_passes >= target, timeout):
                raise AssertionError("the wire tap did not catch up")
        return self.mark()

    def answers(self) -> list[p.Frame]:
        """Every OK and ERR the board sent."""
        with self._lock:
            return list(self._answers)

    def inflation_since(self, t: float) -> list[float]:
        """The inflation pressures the board reported (TEL) from time.monotonic() `t` on."""
        with self._lock:
            return [kpa for when, kpa in self._inflation if when >= t]

    # --- the cable ----------------------------------------------------------------------------

    def cut(self) -> None:
        """The cable is pulled: the host's port goes (its reads fail), the board hears nothing."""
        with self._lock:
            host, self._host = self._host, None
        with contextlib.suppress(FileNotFoundError):
            self.link_path.unlink()
        for fd in host or ():
            with contextlib.suppress(OSError):
                os.close(fd)

    def plug(self) -> None:
        """A fresh pty at the same path."""
        master, slave = os.openpty()
        tty.setraw(slave)  # the tap holds the slave open: no EIO while the host is away
        os.set_blocking(master, False)
        new = self.link_path.with_name(self.link_path.name + ".new")
        with contextlib.suppress(FileNotFoundError):
            new.unlink()
        os.symlink(os.ttyname(slave), new)
        os.replace(new, self.link_path)
        with self._lock:
            self._host = (master, slave)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.cut()
        with contextlib.suppress(OSError):
            os.close(self._board)

    # --- the thread ---------------------------------------------------------------------------

    def _run(self) -> None:
        while not self._stop.is_set():
            host = self._host
            fds = [self._board] + ([host[0]] if host else [])
            try:
                ready, _, _ = select.select(fds, [], [], 0.05)
            except (OSError, ValueError):
                continue  # cut under us
            if host is not None and host[0] in ready:
                data = self._read(host[0])
                if data:
                    self._record(data)
                    self._write(self._board, data)
            else:
                with self._idle:
                    self._idle_passes += 1
                    self._idle.notify_all()
            if self._board in ready:
                data = self._read(self._board)
                self._record_board(data)
                if data and host is not None:
                    self._write(host[0], data)  # what the host does not read is lost

    def _record(self, data: bytes) -> None:
        now = time.monotonic()
        frames = self._decoder.feed(data)
        with self._lock:
            self._frames.extend((now, frame) for frame in frames)

    def _record_board(self, data: bytes) -> None:
        now = time.monotonic()
        for frame in self._board_decoder.feed(data):
            if frame.kind != p.Kind.TELEMETRY:
                with self._lock:
                    self._answers.append(frame)
            else:
                with contextlib.suppress(p.ProtocolError), self._lock:
                    kpa = p.Telemetry.from_frame(frame).inflation_kpa
                    if kpa is not None:
                        self._inflation.append((now, kpa))

    @staticmethod
    def _read(fd: int) -> bytes:
        try:
            return os.read(fd, READ_CHUNK)
        except (BlockingIOError, OSError):
            return b""

    @staticmethod
    def _write(fd: int, data: bytes) -> None:
        """All of it, as a cable would carry it (a board that reads slowly is waited for)."""
        deadline = time.monotonic() + 1.0
        while data and time.monotonic() < deadline:
            try:
                data = data[os.write(fd, data) :]
            except BlockingIOError:
                select.select([], [fd], [], 0.01)
            except OSError:
                return  # the other side went
