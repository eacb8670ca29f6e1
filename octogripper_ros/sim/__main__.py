"""Run a simulated board on a pty without ROS:  python -m octogripper_ros.sim --link PATH.

Useful for driving the real driver against a board in another process (which can then be
frozen with SIGSTOP, killed, or restarted like real firmware).
"""

from __future__ import annotations

import argparse
import signal
import threading

from .factory import LINE_CHOICES, SimSettings, board_runner
from .grippers import FILL_TIME_S
from .scene import SceneError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m octogripper_ros.sim", description=__doc__)
    parser.add_argument(
        "--link",
        default="/tmp/octogripper_sim/board",
        help="path of the symlink to the pty (default %(default)s)",
    )
    parser.add_argument("--scene", default="sheet", help="scene name or YAML path")
    parser.add_argument("--gripper", default="alpha_4_5", choices=sorted(FILL_TIME_S))
    parser.add_argument("--noise-kpa", type=float, default=0.3)
    parser.add_argument("--lines", default="INF+VAC", choices=sorted(LINE_CHOICES))
    parser.add_argument("--seed", type=int, default=-1, help="noise seed (-1 = random)")
    parser.add_argument("--leak-per-s", type=float, default=0.0)
    args = parser.parse_args(argv)
    settings = SimSettings(
        args.scene, args.gripper, args.noise_kpa, args.link, args.seed, args.leak_per_s
    )
    try:
        runner = board_runner(settings, LINE_CHOICES[args.lines]).start()
    except (SceneError, ValueError) as exc:
        parser.exit(2, f"error: {exc}\n")
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    signal.signal(signal.SIGINT, lambda *_: done.set())
    try:
        print(
            f"simulated board ({args.gripper}, scene {args.scene}) at {runner.link_path}\n"
            f"{runner.board.world.contact.describe()}",
            flush=True,
        )
        done.wait()
    finally:
        runner.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
