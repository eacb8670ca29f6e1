"""Test-run isolation for DDS: localhost-only discovery and a domain of this run's own.

Set at import, before any test imports rclpy or starts a child process, so every node of this
run (in-process or spawned) inherits both. Whatever the shell says: a ROS user's shell often
sets ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET or static peers for a real robot, and the tests'
nodes must never reach that robot. The run says so in one line of its header.
"""

import os
import random

_SHELL_RANGE = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
_SHELL_PEERS = os.environ.pop("ROS_STATIC_PEERS", "")
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# Each run gets its own domain so parallel runs on one machine never see each other's nodes.
# Domains 1..101 keep the participant ports valid on Linux. OCTOGRIPPER_TEST_DOMAIN_ID pins one
# (for several suites running side by side on one machine, each with its own).
os.environ["ROS_DOMAIN_ID"] = os.environ.get("OCTOGRIPPER_TEST_DOMAIN_ID") or str(
    random.SystemRandom().randint(1, 101)
)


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
        f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']}{note}"
    )


def pytest_report_header() -> str:
    return dds_confinement()
