"""Transports: how a link reaches its board's bytes (open, read, write, close; no protocol).

`SerialTransport` opens a serial device with pyserial (exclusive, raw) and waits for input with
select() on the port and a wake-up pipe, so a request from another thread interrupts a wait at
once. `SerialPorts` is the transport factory for real boards: a port name is a device path.
Other factories (the boards a plug-in starts, link/ports.py) hand out transports the same way;
the driver's hardware layer only ever sees this interface.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import glob
import os
import select
import stat
from collections.abc import Callable
from typing import Protocol

import serial
from serial.tools import list_ports

READ_CHUNK = 4096
LOCK_SUFFIX = ".lock"  # beside a published pty link: held by the process that serves it


def link_path_problem(path: str | os.PathLike[str]) -> str:
    """Why a board this process starts may not publish its pty link at `path` ('' if it may).

    Publishing replaces `path` with a symlink (through `<path>.new`) and stopping removes it and
    `<path>.lock`: each may be absent or a symlink a board left, the lock an empty file. Any
    other file there is someone's, and would be lost."""
    link = os.fspath(path)
    for name, may_be_file in ((link, False), (link + ".new", False), (link + LOCK_SUFFIX, True)):
        try:
            st = os.lstat(name)
        except FileNotFoundError:
            continue
        except OSError as exc:
            return f"{name} cannot be checked: {exc.strerror}"
        empty_file = stat.S_ISREG(st.st_mode) and not st.st_size
        if stat.S_ISLNK(st.st_mode) or (may_be_file and empty_file):
            continue
        return (
            f"{name} exists and is not a link a board left: it would be replaced and removed; "
            "name a path that does not exist"
        )
    return ""


class TransportError(OSError):
    """A port that must not or cannot be opened; the message says why and what to do."""


class Transport(Protocol):
    name: str  # the port as the user named it, for messages

    def open(self) -> None: ...

    def close(self) -> None: ...

    def read(self, timeout: float) -> bytes:
        """Wait up to `timeout` s for bytes (b'' if none came or wake() was called)."""
        ...

    def write(self, data: bytes) -> None: ...

    def wake(self) -> None:
        """Make a waiting read() return now; safe from any thread."""
        ...


class TransportFactory(Protocol):
    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        """A transport to the board on `port` that must carry `lines` ({'INF', 'VAC'})."""
        ...

    def close(self) -> None:
        """Release whatever the factory started (simulated boards, emulators)."""
        ...


def present_ports() -> list[str]:
    """Serial ports this machine has now, stable by-id names first."""
    by_id = sorted(glob.glob("/dev/serial/by-id/*"))
    return by_id + sorted(port.device for port in list_ports.comports())


def not_a_serial_port(path: str) -> str:
    """Why the existing `path` cannot be a serial port ('' if it may be one), told without
    opening it (opening a serial port resets many boards): a directory, a FIFO, a regular file,
    or a character device whose kernel driver is no tty's (/dev/null)."""
    try:
        st = os.stat(path)
    except OSError:
        return ""  # missing or unreadable: opening it says which
    kinds = {
        stat.S_ISDIR: "a directory",
        stat.S_ISFIFO: "a FIFO",
        stat.S_ISREG: "a regular file",
        stat.S_ISSOCK: "a socket",
        stat.S_ISBLK: "a block device",
    }
    kind = next((text for test, text in kinds.items() if test(st.st_mode)), "")
    if not kind and (driver := _char_driver(st.st_rdev)) not in ("", "tty", "pts"):
        kind = f"a '{driver}' character device"
    if not kind:
        return ""
    return f"{path} is {kind}, not a serial port (a tty): check the 'port' parameter"


def _char_driver(rdev: int) -> str:
    """The kernel subsystem of a character device ('tty' for serial ports), from sysfs, else
    the driver name of its major number (/proc/devices: 'pts' for ptys); '' if neither tells."""
    major, minor = os.major(rdev), os.minor(rdev)
    subsystem = f"/sys/dev/char/{major}:{minor}/subsystem"
    if os.path.exists(subsystem):
        return os.path.basename(os.path.realpath(subsystem))
    try:
        with open("/proc/devices", encoding="ascii") as devices:
            for line in devices:
                if line.startswith("Block"):
                    break
                number, _, name = line.strip().partition(" ")
                if number == str(major):
                    return name
    except OSError:
        pass
    return ""


def refuse_stale_link(path: str) -> None:
    """A published pty link whose owner is gone may point at a pty another process now holds.

    A process that publishes a link to its pty (the simulated board, an emulated MCU) holds an
    flock on `<link>.lock` while it serves it; a lock nobody holds means the link is stale.
    """
    lock = path + LOCK_SUFFIX
    if not os.path.islink(path) or not os.path.exists(lock):
        return
    with open(lock, "rb") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return  # its owner is alive
        fcntl.flock(handle, fcntl.LOCK_UN)
    raise TransportError(
        errno.ESTALE,
        f"{path} is a stale link left by a board process that has gone (it points at "
        f"{os.readlink(path)}, which may now belong to another program): not opened; start "
        "the board again, or remove the link",
    )


class SerialTransport:
    def __init__(self, name: str, baud: int, device: Callable[[], str | None] | None = None):
        """`device` gives the path to open each time (default: `name` itself); None = gone."""
        self.name = name
        self.baud = baud
        self._device = device or (lambda: name)
        self._serial: serial.Serial | None = None
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_r, False)
        os.set_blocking(self._wake_w, False)

    def open(self) -> None:
        path = self._device()
        if path is None:
            raise FileNotFoundError(errno.ENOENT, "No such file or directory", self.name)
        if path == self.name:
            refuse_stale_link(path)
        if why := not_a_serial_port(path):
            raise TransportError(errno.ENOTTY, why)
        self._serial = serial.Serial(path, self.baud, timeout=0, write_timeout=0.5, exclusive=True)

    def close(self) -> None:
        ser, self._serial = self._serial, None
        if ser is not None:
            with contextlib.suppress(Exception):
                ser.close()

    def read(self, timeout: float) -> bytes:
        ser = self._serial
        if ser is None:
            raise serial.SerialException(f"{self.name} is not open")
        fd = ser.fileno()
        ready, _, _ = select.select([fd, self._wake_r], [], [], max(0.0, timeout))
        if self._wake_r in ready:
            with contextlib.suppress(BlockingIOError):
                os.read(self._wake_r, READ_CHUNK)
        if fd not in ready:
            return b""
        data = os.read(fd, READ_CHUNK)
        if not data:
            raise serial.SerialException(f"{self.name} returned no data: device disconnected?")
        return data

    def write(self, data: bytes) -> None:
        ser = self._serial
        if ser is None:
            raise serial.SerialException(f"{self.name} is not open")
        ser.write(data)

    def wake(self) -> None:
        with contextlib.suppress(BlockingIOError, OSError):
            os.write(self._wake_w, b"w")

    def __del__(self) -> None:
        for fd in (self._wake_r, self._wake_w):
            with contextlib.suppress(OSError):
                os.close(fd)


class SerialPorts:
    """The factory for real boards: the port names a serial device."""

    def __init__(self, baud: int) -> None:
        self.baud = baud

    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        return SerialTransport(port, self.baud)

    def close(self) -> None:
        pass


class PortRouter:
    """Picks a factory by port name (a board plug-in's ports, link/ports.py), the rest to
    `default`."""

    def __init__(self, routes: dict[str, TransportFactory], default: TransportFactory) -> None:
        self.routes = routes
        self.default = default

    def factory_for(self, port: str) -> TransportFactory:
        """The factory that serves `port`."""
        return self.routes.get(port, self.default)

    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        return self.factory_for(port).transport(port, lines)

    def close(self) -> None:
        for factory in [*self.routes.values(), self.default]:
            factory.close()
