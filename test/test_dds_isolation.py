"""Each test run, and each of its xdist workers, has a DDS domain of its own, on localhost."""

from __future__ import annotations

import os

from conftest import worker_domain


def test_this_process_is_confined_to_localhost_in_its_workers_own_domain() -> None:
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    run = int(
        os.environ.get("OCTOGRIPPER_TEST_DOMAIN_ID") or os.environ["OCTOGRIPPER_RUN_DOMAIN_ID"]
    )
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    assert os.environ["ROS_DOMAIN_ID"] == str(worker_domain(run, worker))


def test_workers_get_consecutive_domains_within_the_valid_range() -> None:
    assert [worker_domain(41, f"gw{n}") for n in range(3)] == [41, 42, 43]
    assert [worker_domain(100, f"gw{n}") for n in range(3)] == [100, 101, 1]
    assert len({worker_domain(d, "gw1") for d in range(1, 102)}) == 101
