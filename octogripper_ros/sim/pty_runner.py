"""Runs a SimBoard behind a real pseudo-terminal, in a thread, at a stable path.

The driver opens `link_path` (a symlink to the pty's slave device) with pyserial exactly as it
would open /dev/ttyUSB0. Cutting the link closes the pty and removes the symlink, as when a USB
cable is pulled; restoring it creates a fresh pty at the same path.

While it serves the link, the runner holds an flock on `<link_path>.lock`: a link whose lock
nobody holds was left by a process that died, and may point at a pty someone else has now
(transport.refuse_stale_link). Stopping removes the link, the lock file and a temporary dir.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import math
import os
import select
import tempfile
import threading
import time
import tty
import weakref
from pathlib import Path
from typing import IO

from ..link import LOCK_SUFFIX, link_path_problem
from .board import SimBoard

# Read at most this much before the board's periodic work runs again: a flood of requests costs
# the telemetry a few milliseconds at most (4096 bytes of ID frames took ~90 ms to answer).
READ_CHUNK = 512


class PtyBoardRunner:
    def __init__(self, board: SimBoard, link_path: str | os.PathLike[str] | None = None) -> None:
        self.board = board
        # The directories this runner made, deepest first: removed with its files if empty
        # (a launch's per-launch directory included; one another board still uses stays).
        self._made_dirs: list[Path] = []
        if link_path is None:
            self._made_dirs.append(Path(tempfile.mkdtemp(prefix="octogripper_sim_")))
            link_path = self._made_dirs[0] / "board"
        self.link_path = Path(link_path)
        if why := link_path_problem(self.link_path):
            raise ValueError(why)
        self._owner: IO[bytes] | None = None
        # Even if stop() is never called, the files go when the interpreter exits.
        self._cleanup = weakref.finalize(self, _remove, self.link_path, self._made_dirs)
        self._lock = threading.Lock()
        self._master: int | None = None
        self._slave: int | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        # Bytes of whole frames the pty had no room for while nobody read it: lost, as on a UART
        # (but never part of a frame: one the pty took half of goes out whole first).
        self.bytes_dropped = 0
        self._unsent = b""  # the rest of the frame a full pty cut
        # set to a list to record (arrival time, bytes) of everything the host wrote, as the
        # wire carried it: the board itself may be frozen and ignore it
        self.wire_log: list[tuple[float, bytes]] | None = None
        self.last_heard = -math.inf  # time.monotonic() of the host's last bytes

    def linger_for_host(self, quiet_s: float = 0.3, at_most_s: float = 2.0) -> None:
        """Serve on while a host is still talking, until it has been silent `quiet_s` (it has
        closed the port) or `at_most_s` have passed: a launch stops its board and driver at
        once, and the driver's last VENT must find the board still there."""
        deadline = time.monotonic() + at_most_s
        while (now := time.monotonic()) < deadline and now - self.last_heard < quiet_s:
            self._stop.wait(0.02)

    @property
    def slave_name(self) -> str | None:
        """The pty device itself (None while the link is cut)."""
        slave = self._slave
        try:
            return None if slave is None else os.ttyname(slave)
        except OSError:  # cut under us
            return None

    def start(self) -> PtyBoardRunner:
        """Publish the link and serve it; ValueError if `link_path` is someone else's file."""
        if why := link_path_problem(self.link_path):
            raise ValueError(why)
        directory = self.link_path.parent
        while not directory.exists():  # deepest first, as they are to be removed
            self._made_dirs.append(directory)
            directory = directory.parent
        self.link_path.parent.mkdir(parents=True, exist_ok=True)
        self._owner = open(str(self.link_path) + LOCK_SUFFIX, "ab")  # noqa: SIM115 - held open
        try:
            fcntl.flock(self._owner, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as exc:
            self._owner.close()
            self._owner = None
            raise RuntimeError(f"another simulated board already serves {self.link_path}") from exc
        self._open_pty()
        self._thread = threading.Thread(target=self._loop, name="sim-board", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self._close_pty()
        self._cleanup()  # the files first, then the lock: no newcomer's lock file is removed
        owner, self._owner = self._owner, None
        if owner is not None:
            owner.close()

    def __enter__(self) -> PtyBoardRunner:
        return self.start()

    def __exit__(self, *_exc: object) -> None:
        self.stop()

    # --- fault injection: the link ----------------------------------------------------------

    def cut_link(self) -> None:
        """The cable is pulled: the port disappears and the host's reads fail."""
        self._close_pty()

    def restore_link(self) -> None:
        """The cable is plugged back in: a new device appears at the same path."""
        if self._master is None:
            self._open_pty()

    # --- internals --------------------------------------------------------------------------

    def _open_pty(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave)  # no echo, no line discipline: bytes pass as they are
        os.set_blocking(master, False)
        tmp = self.link_path.with_name(self.link_path.name + ".new")
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        os.symlink(os.ttyname(slave), tmp)
        os.replace(tmp, self.link_path)  # atomic: a reader never sees a half-made link
        with self._lock:
            self._master, self._slave = master, slave

    def _close_pty(self) -> None:
        with self._lock:
            master, slave = self._master, self._slave
            self._master = self._slave = None
            self._unsent = b""  # a new pty starts at a frame's start
        if self.link_path.is_symlink():  # a file that took its place since is someone's
            with contextlib.suppress(FileNotFoundError):
                self.link_path.unlink()
        for fd in (master, slave):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)

    def _loop(self) -> None:
        board = self.board
        while not self._stop.is_set():
            master = self._master
            now = time.monotonic()
            timeout = max(0.0, board.next_deadline(now) - now)
            if master is None:
                board.tick(now)  # the board still runs (and trips its watchdog) unplugged
                self._stop.wait(timeout)
                continue
            try:
                wait_write = [master] if self._unsent else []
                ready, _, _ = select.select([master], wait_write, [], timeout)
            except (OSError, ValueError):
                continue  # the pty was closed under us by cut_link
            now = time.monotonic()
            if ready:
                try:
                    data = os.read(master, READ_CHUNK)
                except BlockingIOError:
                    data = b""
                except OSError:
                    continue
                if data:
                    self.last_heard = now
                    if self.wire_log is not None:
                        self.wire_log.append((now, data))
                    board.receive(data, now)
            self._send(master, board.tick(now))

    def _send(self, master: int, data: bytes) -> None:
        """Whole frames only: the rest of a frame the pty cut goes first; while the pty cannot
        take it, what the board sends meanwhile is dropped, frame by frame."""
        if self._unsent:
            self._unsent = self._unsent[self._write(master, self._unsent) :]
            if self._unsent:
                self.bytes_dropped += len(data)
                return
        if not data:
            return
        n = self._write(master, data)
        if n < len(data):
            cut = n > 0 and data[n - 1] != ord("\n")
            end = data.find(b"\n", n) + 1 if cut else n
            self._unsent = data[n:end]
            self.bytes_dropped += len(data) - end

    @staticmethod
    def _write(master: int, data: bytes) -> int:
        try:
            return os.write(master, data)
        except BlockingIOError:
            return 0
        except OSError as exc:
            if exc.errno not in (errno.EBADF, errno.EIO):
                raise
            return len(data)  # the link was cut: gone, as with the cable


def _remove(link_path: Path, made_dirs: list[Path]) -> None:
    # Only what a board makes, a link and an empty lock: a file that appeared since is someone's.
    lock = Path(str(link_path) + LOCK_SUFFIX)
    for path, ours in ((link_path, link_path.is_symlink()), (lock, _empty_file(lock))):
        if ours:
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
    for directory in made_dirs:
        with contextlib.suppress(OSError):  # not empty: another board's files are in it
            directory.rmdir()


def _empty_file(path: Path) -> bool:
    try:
        return path.is_file() and not path.is_symlink() and path.stat().st_size == 0
    except OSError:
        return False
