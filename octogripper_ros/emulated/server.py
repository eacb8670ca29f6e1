"""One emulated board: the simavr harness running the firmware, served by the plant.

Runs as its own process (`python -m octogripper_ros.emulated`), so the plant's 2 kHz lockstep
with the emulator never waits for another program's interpreter lock. The harness asks over a
socket pair every 0.5 ms of emulated time: "time, valves, PWM" -> "both sensors' outputs".
Lines on stdin drive the rig (not the board): `reset` (the MCU's reset button), `sensor
inflation|vacuum open|ok` (a cut wire), `fill-stuck on|off`, `exhaust-blocked on|off`,
`leak <fraction per s>`; `counters` reads the firmware's own (`ok answers_dropped N`: answers it
dropped for want of TX room since its last reset). Each is answered on stdout with `ok ...` or
`error ...`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

from ..link import link_path_problem
from ..sim.factory import make_world
from ..sim.grippers import FILL_TIME_S, gripper_params
from ..sim.scene import SceneError, load_scene
from . import paths
from .calibration import load_calibration
from .plant import OUTPUTS, BoardPlant

# emulated time s, valve bits, reserved, PWM duty 0..1, the firmware's dropped-answer count
REQUEST = struct.Struct("<dBBfI")
REPLY = struct.Struct("<ff")  # inflation and vacuum sensor outputs / supply
READY_TIMEOUT_S = 10.0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m octogripper_ros.emulated", description=__doc__)
    parser.add_argument("--link", default="/tmp/octogripper_emu/board", help="pty symlink path")
    parser.add_argument("--scene", default="sheet", help="scene name or YAML path")
    parser.add_argument("--gripper", default="alpha_4_5", choices=sorted(FILL_TIME_S))
    parser.add_argument("--noise-kpa", type=float, default=0.3)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--leak-per-s", type=float, default=0.0, help="inflation leak")
    parser.add_argument("--output", default="valves", choices=OUTPUTS, help="inflation output")
    parser.add_argument("--trace", default=None, help="event trace of the harness (bench/)")
    parser.add_argument("--exit-on-stdin-eof", action="store_true", help=argparse.SUPPRESS)
    return parser


class Rig:
    """The plant behind one harness process, and the commands that disturb it."""

    def __init__(
        self, plant: BoardPlant, harness: subprocess.Popen[bytes], sock: socket.socket
    ) -> None:
        self.plant, self.harness, self.sock = plant, harness, sock
        self.answers_dropped = 0  # as the harness last read it from the firmware's RAM

    def serve(self) -> None:
        request = bytearray(REQUEST.size)
        view = memoryview(request)
        sock, plant = self.sock, self.plant
        while True:
            got = 0
            while got < REQUEST.size:
                n = sock.recv_into(view[got:])
                if n == 0:
                    return  # the harness ended
                got += n
            time_s, valves, _, duty, self.answers_dropped = REQUEST.unpack(request)
            sock.sendall(REPLY.pack(*plant.step(time_s, valves, duty)))

    def command(self, line: str) -> str:
        words = line.split()
        faults = self.plant.faults
        match words:
            case ["reset"]:
                os.kill(self.harness.pid, signal.SIGUSR1)
            case ["sensor", ("inflation" | "vacuum") as which, ("open" | "ok") as state]:
                (faults.open_sensors.add if state == "open" else faults.open_sensors.discard)(which)
            case ["fill-stuck", ("on" | "off") as state]:
                faults.fill_stuck_open = state == "on"
            case ["exhaust-blocked", ("on" | "off") as state]:
                faults.exhaust_blocked = state == "on"
            case ["leak", rate]:
                self.plant.world.set_leak(float(rate))
            case ["counters"]:
                return f"ok answers_dropped {self.answers_dropped}"
            case _:
                return f"error unknown command {line.strip()!r}"
        return f"ok {line.strip()}"


def _read_commands(rig: Rig, exit_on_eof: bool) -> None:
    for line in sys.stdin:
        if line.strip():
            try:
                answer = rig.command(line)
            except (ValueError, ProcessLookupError) as exc:
                answer = f"error {exc}"
            print(answer, flush=True)
    if exit_on_eof:  # whoever started us is gone: so is the board
        rig.harness.terminate()


def _start_harness(args: argparse.Namespace) -> tuple[subprocess.Popen[bytes], socket.socket]:
    ours, theirs = socket.socketpair()
    cmd = [str(paths.harness()), "--elf", str(paths.elf(args.output)), "--link", args.link]
    cmd += ["--plant-fd", str(theirs.fileno())]
    if args.trace:
        cmd += ["--trace", args.trace]
    harness = subprocess.Popen(cmd, pass_fds=[theirs.fileno()], stdout=sys.stderr)
    theirs.close()
    return harness, ours


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        world = make_world(
            gripper_params(args.gripper),
            load_scene(args.scene),
            args.noise_kpa,
            args.seed,
            args.leak_per_s,
        )
        plant = BoardPlant(world, load_calibration(), args.output)
        link = Path(args.link)
        if why := link_path_problem(link):
            raise ValueError(why)
        link.parent.mkdir(parents=True, exist_ok=True)
        harness, sock = _start_harness(args)
    except (SceneError, paths.FirmwareNotBuilt, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    rig = Rig(plant, harness, sock)
    signal.signal(signal.SIGTERM, lambda *_: harness.terminate())
    signal.signal(signal.SIGINT, lambda *_: harness.terminate())
    deadline = time.monotonic() + READY_TIMEOUT_S
    while not link.exists():
        if harness.poll() is not None or time.monotonic() > deadline:
            print(f"error: the harness did not bring up {link}", file=sys.stderr)
            harness.kill()
            return 1
        time.sleep(0.005)
    threading.Thread(target=_read_commands, args=(rig, args.exit_on_stdin_eof), daemon=True).start()
    print(f"ready {link} ({args.output}, {args.gripper}, scene {args.scene})", flush=True)
    try:
        rig.serve()
    finally:
        with contextlib.suppress(ProcessLookupError):
            harness.terminate()
        code = harness.wait()
    return 0 if code in (0, -signal.SIGTERM) else code


if __name__ == "__main__":
    raise SystemExit(main())
