"""Mutation testing of the safety paths:  make mutants  (mutmut; not part of make test).

    python scripts/mutants.py [--max-children N]

mutmut (requirements-mutants.txt) changes the code of octogripper_ros/safety.py, link/engine.py,
link/handshake.py, link/events.py, hardware.py (with inflation_path.py, board_links.py,
hardware_types.py) and board_faults.py one small edit at a time (a comparison flipped, a constant
changed, a call removed, ...) and runs the tests that cover the changed function against each
mutant: a mutant the tests do not notice "survives". The run happens in a copy of the
repository under build/mutants/ with its own mutmut configuration, so nothing here touches the
project's files.
Prints the score and every survivor by name (`mutmut show <name>` in build/mutants/ shows the
edit); docs/MUTANTS.md explains the survivors that are not on a safety path.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "build" / "mutants"
MUTATED = [
    "octogripper_ros/safety.py",
    "octogripper_ros/link/engine.py",
    "octogripper_ros/link/handshake.py",
    "octogripper_ros/link/events.py",
    "octogripper_ros/hardware.py",
    "octogripper_ros/hardware_types.py",
    "octogripper_ros/inflation_path.py",
    "octogripper_ros/board_links.py",
    "octogripper_ros/board_faults.py",
]
# The tests that drive those modules with no ROS and no real time (a mutant that hangs a
# thread or a node would only measure the timeout).
TESTS = [
    "test/test_safety.py",
    "test/test_safety_property.py",
    "test/test_link_engine.py",
    "test/test_link_engine_requests.py",
    "test/test_link_shell.py",
    "test/test_fuzz_device.py",
    "test/test_hardware.py",
    "test/test_hardware_faults.py",
    "test/test_hardware_links.py",
    "test/test_hardware_ramp.py",
    "test/test_hardware_commanding.py",
    "test/test_board_faults.py",
]
COPIED = ["octogripper_ros", "test", "config", "pyproject.toml", "setup.py", "package.xml"]


def stage() -> None:
    """A copy of the repository with a [mutmut] section of its own."""
    if WORK.exists():
        shutil.rmtree(WORK)
    WORK.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", ".hypothesis", "*.egg-info")
    for name in COPIED:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, WORK / name, ignore=ignore)
        else:
            shutil.copy2(source, WORK / name)
    lines = "\n    ".join
    config = (ROOT / "setup.cfg").read_text() + (
        "\n[mutmut]\n"
        "source_paths = octogripper_ros\n"
        "also_copy =\n    config\n"
        f"only_mutate =\n    {lines(MUTATED)}\n"
        f"pytest_add_cli_args_test_selection =\n    {lines(TESTS)}\n"
        "pytest_add_cli_args =\n    -p\n    no:cacheprovider\n    -q\n"
    )
    (WORK / "setup.cfg").write_text(config)


def mutmut(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, OCTOGRIPPER_MUTANTS="1")  # test/hypothesis_profiles.py: no shrinking
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    command = [str(Path(sys.executable).with_name("mutmut")), *args]
    return subprocess.run(command, cwd=WORK, env=env, text=True, capture_output=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--max-children", type=int, default=2, help="parallel test processes")
    args = parser.parse_args()
    stage()
    run = mutmut("run", "--max-children", str(args.max_children))
    if run.returncode != 0:
        print(run.stdout[-4000:], run.stderr[-4000:], sep="\n", file=sys.stderr)
        return 1
    mutmut("export-cicd-stats")
    stats = json.loads((WORK / "mutants" / "mutmut-cicd-stats.json").read_text())
    results = mutmut("results").stdout.splitlines()
    survivors = [
        line.split(":")[0].strip() for line in results if line.strip().endswith("survived")
    ]
    others = [
        line.strip()
        for line in results
        if line.strip() and not line.strip().endswith(("survived", "killed"))
    ]
    killed, total = stats["killed"], stats["total"]
    timeouts = stats.get("timeout", 0)
    caught = killed + timeouts
    print(f"mutation score: {caught}/{total} mutants killed ({caught / max(1, total):.1%})")
    print(f"  by a failing test {killed}, by a timeout {timeouts}, survived {stats['survived']}")
    for key in ("no_tests", "skipped", "suspicious", "segfault"):
        if stats.get(key):
            print(f"  {key}: {stats[key]}")
    for name in survivors:
        print(f"  survived: {name}")
    for line in others:
        print(f"  {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
