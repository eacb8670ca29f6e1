"""Test-run isolation for DDS: localhost-only discovery and a domain of this run's own.

Set at import, before any test imports rclpy or starts a child process, so every node of this
run (in-process or spawned) inherits both. Whatever the shell says: a ROS user's shell often
sets ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET or static peers for a real robot, and the tests'
nodes must never reach that robot. The run says so in one line of its header.
"""

import os
import random

import pytest

_SHELL_RANGE = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
_SHELL_PEERS = os.environ.pop("ROS_STATIC_PEERS", "")
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# Each run gets its own domain so parallel runs on one machine never see each other's nodes, and
# each pytest-xdist worker one more (worker gwN: the run's domain + N), so the nodes of tests
# running side by side never meet. Domains 1..101 keep the participant ports valid on Linux.
# OCTOGRIPPER_TEST_DOMAIN_ID pins the run's domain (for suites side by side on one machine: leave
# room for the workers); otherwise the first process picks one and its workers inherit it.
_RUN_DOMAIN = os.environ.get("OCTOGRIPPER_TEST_DOMAIN_ID") or os.environ.setdefault(
    "OCTOGRIPPER_RUN_DOMAIN_ID", str(random.SystemRandom().randint(1, 101))
)
_WORKER = os.environ.get("PYTEST_XDIST_WORKER", "gw0")  # xdist sets it before this import


def worker_domain(run_domain: int, worker: str) -> int:
    """The domain of xdist worker `worker` ("gw0", "gw1", ...) in a run on `run_domain`."""
    return (run_domain - 1 + int(worker.removeprefix("gw"))) % 101 + 1


os.environ["ROS_DOMAIN_ID"] = str(worker_domain(int(_RUN_DOMAIN), _WORKER))


def dds_confinement() -> str:
    """The one line that says how this run's DDS traffic is confined."""
    overridden = []
    if _SHELL_RANGE and _SHELL_RANGE != "LOCALHOST":
        overridden.append(f"ROS_AUTOMATIC_DISCOVERY_RANGE={_SHELL_RANGE}")
    if _SHELL_PEERS:
        overridden.append(f"ROS_STATIC_PEERS={_SHELL_PEERS}")
    note = f" (the shell's {', '.join(overridden)} ignored)" if overridden else ""
    return (
        "DDS: test nodes confined to localhost, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, "
        f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (+N on xdist worker gwN){note}"
    )


def pytest_report_header() -> str:
    return dds_confinement()


# make test runs two pytest-xdist workers (--dist loadgroup). Everything real-time (the tests that
# start ROS nodes, and the board tests: the emulated firmware, the pty boards) is one group: one
# worker runs it, one test at a time as without xdist, never beside another real-time test. The
# other worker takes the rest file by file (a module's fixtures are built once), in its own
# domain: a node it starts (test_bad_config's) never meets the ROS tests' nodes.
REAL_TIME_BOARD_MODULES = {
    "test_board_conformance",
    "test_firmware_board",
    "test_driver_on_firmware",
    "test_device",
    "test_transport",
}


def real_time(item: pytest.Item) -> bool:
    return bool(item.get_closest_marker("ros")) or item.path.stem in REAL_TIME_BOARD_MODULES


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if not config.pluginmanager.hasplugin("xdist"):  # e.g. colcon test on a ROS install
        return
    for item in items:
        item.add_marker(pytest.mark.xdist_group("real_time" if real_time(item) else item.path.stem))
