"""SIGINT, SIGTERM and SIGHUP as a request to stop, never as an exception anywhere in the code.

rclpy's own handlers shut the ROS context down from a thread of their own the moment a signal
arrives, then raise KeyboardInterrupt wherever the main thread happens to be: the link thread
then publishes on a dead context (and died of it, taking the last VENT with it), and an
interrupt inside the clean-up ended the process with the signal's status before the board was
vented. With `StopSignals` the signal only sets a flag and calls back from a thread of its own
(Python writes the signal number to a wake-up pipe; a thread waits on it): the node ends the way
it always does — vent, close, then the ROS context — and the process exits 0.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Callable
from types import FrameType

# Ctrl-C, what launch and systemd send, and a terminal that closes under `ros2 run`. SIGINT and
# SIGTERM are taken even when the process started with them ignored (a background job ignores
# SIGINT, yet launch stops its processes with it, as rclpy's own handlers assume); SIGHUP only if
# not (`nohup` ignores it so the process outlives its terminal).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
ALWAYS_TAKEN = (signal.SIGINT, signal.SIGTERM)


class StopSignals:
    """While installed (main thread only), SIGINT, SIGTERM and SIGHUP call `on_stop(signal
    name)` once, on a thread of this object's; a repeat is ignored (the stop is already under
    way). A SIGHUP the process was started ignoring (`nohup`) stays ignored."""

    _installed: StopSignals | None = None

    @classmethod
    def install(cls) -> StopSignals:
        """The process's one instance, made now if there is none yet: an executable takes the
        signals over before its heavy imports (nodes/entry.py), run_node finds them taken."""
        if cls._installed is None:
            cls._installed = cls()
        return cls._installed

    def __init__(self) -> None:
        self.received: str | None = None  # the first stop signal's name, once one came
        self._lock = threading.Lock()
        self._on_stop: Callable[[str], None] | None = None
        self._read, self._write = os.pipe()
        os.set_blocking(self._write, False)
        self._previous_fd = signal.set_wakeup_fd(self._write, warn_on_full_buffer=False)
        self._previous = {
            signum: signal.signal(signum, _ignore)
            for signum in STOP_SIGNALS
            if signum in ALWAYS_TAKEN or signal.getsignal(signum) is not signal.SIG_IGN
        }
        self._thread = threading.Thread(target=self._watch, name="stop signals", daemon=True)
        self._thread.start()

    def when_stopped(self, on_stop: Callable[[str], None]) -> None:
        """Call `on_stop` at the first stop signal (now, if one already came)."""
        with self._lock:
            self._on_stop = on_stop
            received = self.received
        if received is not None:
            on_stop(received)

    def ignore_from_now(self) -> None:
        """The process is about to exit: a stop signal from now on is dropped by the kernel.
        (Python's finalization gives a signal with a Python handler its default action back,
        which for SIGTERM ends the process with status 143 in the middle of its teardown; one
        ignored stays ignored.)"""
        for signum in self._previous:
            signal.signal(signum, signal.SIG_IGN)

    def uninstall(self) -> None:
        """The previous handlers back; the watching thread ends."""
        if StopSignals._installed is self:
            StopSignals._installed = None
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        signal.set_wakeup_fd(self._previous_fd)
        os.close(self._write)  # the thread reads end-of-file and ends
        self._thread.join(timeout=1.0)

    def _watch(self) -> None:
        try:
            while data := os.read(self._read, 64):
                for signum in data:
                    if signum in STOP_SIGNALS:
                        self._stop(signal.Signals(signum).name)
        finally:
            with contextlib.suppress(OSError):
                os.close(self._read)

    def _stop(self, name: str) -> None:
        with self._lock:
            if self.received is not None:
                return
            self.received = name
            on_stop = self._on_stop
        if on_stop is not None:
            on_stop(name)


def _ignore(_signum: int, _frame: FrameType | None) -> None:
    """The Python-level handler does nothing: the wake-up pipe carries the signal."""
