"""Test-run isolation for DDS: localhost-only discovery and a domain of this run's own.

Set at import, before any test imports rclpy or starts a child process, so every node of this
run (in-process or spawned) inherits both.
"""

import os
import random

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
if os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] != "LOCALHOST":
    raise RuntimeError("tests must run with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST")
# Each run gets its own domain so parallel runs on one machine never see each other's nodes.
# Domains 1..101 keep the participant ports valid on Linux. OCTOGRIPPER_TEST_DOMAIN_ID pins one
# (for several suites running side by side on one machine, each with its own).
os.environ["ROS_DOMAIN_ID"] = os.environ.get("OCTOGRIPPER_TEST_DOMAIN_ID") or str(
    random.SystemRandom().randint(1, 101)
)
