"""EmulatedBoard: the reference firmware on simavr, in a process of its own, behind a pty.

The same shape as sim.pty_runner.PtyBoardRunner (start/stop/link_path, a context manager), so
anything that opens a simulated board's port can open this one. `reset()` presses the MCU's
reset button; `rig(...)` sends a command to the plant (a cut sensor wire, a stuck valve).
"""

from __future__ import annotations

import contextlib
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..link import link_path_problem
from .paths import FirmwareNotBuilt, elf, harness

START_TIMEOUT_S = 15.0
COMMAND_TIMEOUT_S = 5.0


class EmulatedBoard:
    def __init__(
        self,
        link_path: str | os.PathLike[str] | None = None,
        scene: str = "sheet",
        gripper: str = "alpha_4_5",
        noise_kpa: float = 0.3,
        output: str = "valves",
        seed: int | None = None,
        trace: str | os.PathLike[str] | None = None,
        leak_per_s: float = 0.0,
    ) -> None:
        self._tmpdir: str | None = None
        if link_path is None:
            self._tmpdir = tempfile.mkdtemp(prefix="octogripper_emu_")
            link_path = Path(self._tmpdir) / "board"
        self.link_path = Path(link_path)
        self.options = ["--scene", scene, "--gripper", gripper, "--noise-kpa", str(noise_kpa)]
        self.options += ["--output", output]
        if seed is not None:
            self.options += ["--seed", str(seed)]
        if trace is not None:
            self.options += ["--trace", str(trace)]
        if leak_per_s:
            self.options += ["--leak-per-s", str(leak_per_s)]
        self.output = output
        self._process: subprocess.Popen[bytes] | None = None
        self._pending = b""  # what the process printed past the last line read

    def start(self) -> EmulatedBoard:
        """Start the emulator; ValueError if `link_path` is someone else's file."""
        if why := link_path_problem(self.link_path):
            raise ValueError(why)
        harness(), elf(self.output)  # fail here, with the command that builds them
        package_root = str(Path(__file__).resolve().parents[2])
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
        cmd = [sys.executable, "-m", "octogripper_ros.emulated", "--link", str(self.link_path)]
        self._process = subprocess.Popen(
            [*cmd, *self.options, "--exit-on-stdin-eof"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            bufsize=0,
            env=env,
        )
        line = self._read_line(START_TIMEOUT_S)
        if not line.startswith("ready"):
            self.stop()
            raise RuntimeError(f"the emulated board did not start: {line or 'no answer'}")
        return self

    def stop(self) -> None:
        process, self._process = self._process, None
        if process is None:
            return
        try:
            self._end(process)
        finally:
            if self._tmpdir is not None:
                shutil.rmtree(self._tmpdir, ignore_errors=True)

    def _end(self, process: subprocess.Popen[bytes]) -> None:
        with contextlib.suppress(OSError):
            process.stdin.close()  # type: ignore[union-attr]
        process.terminate()
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()

    def __enter__(self) -> EmulatedBoard:
        return self.start()

    def __exit__(self, *_exc: object) -> None:
        self.stop()

    @property
    def running(self) -> bool:
        return self._process is not None and self._process.poll() is None

    def reset(self) -> None:
        """Press the MCU's reset button: the firmware restarts from its reset vector."""
        self.rig("reset")

    def answers_dropped(self) -> int:
        """Answers the firmware dropped for want of TX room since its last reset (its own
        counter, read from the emulated MCU's RAM)."""
        return int(self.rig("counters").split()[-1])

    def rig(self, command: str) -> str:
        """Disturb the rig: 'sensor inflation open', 'fill-stuck on', 'leak 0.5', ...; returns
        the answer ('ok ...')."""
        if self._process is None or self._process.stdin is None:
            raise RuntimeError("the emulated board is not running")
        self._process.stdin.write(command.encode() + b"\n")
        answer = self._read_line(COMMAND_TIMEOUT_S)
        if not answer.startswith("ok"):
            raise RuntimeError(f"rig command {command!r}: {answer or 'no answer'}")
        return answer

    def _read_line(self, timeout: float) -> str:
        assert self._process is not None and self._process.stdout is not None
        fd = self._process.stdout.fileno()
        deadline = time.monotonic() + timeout
        while b"\n" not in self._pending:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                return ""
            chunk = os.read(fd, 4096)
            if not chunk:
                return ""
            self._pending += chunk
        line, self._pending = self._pending.split(b"\n", 1)
        return line.decode(errors="replace").strip()


__all__ = ["EmulatedBoard", "FirmwareNotBuilt"]
