"""Test-run isolation for DDS: localhost-only discovery and a domain of this run's own.

Set at import, before any test imports rclpy or starts a child process, so every node of this
run (in-process or spawned) inherits both. Whatever the shell says: a ROS user's shell often
sets ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET or static peers for a real robot, and the tests'
nodes must never reach that robot. The run says so in one line of its header.
"""

import os
import random
import subprocess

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
    "test_board_contact_wire",
    "test_firmware_board",
    "test_driver_on_firmware",
    "test_device",
    "test_transport",
}


def real_time(item: pytest.Item) -> bool:
    return bool(item.get_closest_marker("ros")) or item.path.stem in REAL_TIME_BOARD_MODULES


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    _skip_firmware_params(items)
    if not config.pluginmanager.hasplugin("xdist"):  # e.g. colcon test on a ROS install
        return
    for item in items:
        item.add_marker(pytest.mark.xdist_group("real_time" if real_time(item) else item.path.stem))


# --- The firmware's builds ------------------------------------------------------------------
# The firmware tests need firmware/build/ (gcc for the host build of the protocol core; gcc-avr,
# avr-libc and simavr for the ELF on the emulated MCU). A run that finds them missing builds
# them if the tools are there; if it cannot, the modules that need them are skipped with one
# line naming the packages and the make target. `make test` (OCTOGRIPPER_REQUIRE_FIRMWARE=1)
# builds them first and never skips: a missing build fails there.
FIRMWARE_DEBS = "make gcc gcc-avr avr-libc simavr libsimavr-dev libsimavrparts1 libelf-dev"
FIRMWARE_BUILDS = {
    "host": ("libocto_core.so", "libocto_core_vac.so", "test_core"),
    "all": ("octoboard.elf", "octoboard-proportional.elf", "octoboard-emu"),
}
FIRMWARE_MODULES = {
    "test_firmware_core": "host",
    "test_firmware_safety": "host",
    "test_contact_c": "host",
    "test_firmware_board": "all",
    "test_driver_on_firmware": "all",
}
_firmware_missing: dict[str, str] = {}  # make target -> why its build is missing


def firmware_required() -> bool:
    return os.environ.get("OCTOGRIPPER_REQUIRE_FIRMWARE", "") == "1"


def _build_firmware() -> None:
    from octogripper_ros.emulated.paths import firmware_dir

    build = firmware_dir() / "build"
    for target, outputs in FIRMWARE_BUILDS.items():
        if all((build / name).exists() for name in outputs):
            continue
        try:
            run = subprocess.run(
                ["make", "-C", str(firmware_dir()), target],
                capture_output=True,
                text=True,
                timeout=600,
            )
            failed = run.returncode != 0
        except (OSError, subprocess.TimeoutExpired):
            failed = True
        if failed or not all((build / name).exists() for name in outputs):
            _firmware_missing[target] = (
                f"firmware tests skipped: no firmware/build ({target}) and it cannot be built "
                f"here; they need the Debian packages {FIRMWARE_DEBS} (`make firmware-deps`) "
                "and `make firmware-emulator`"
            )


def pytest_configure(config: pytest.Config) -> None:
    if hasattr(config, "workerinput"):  # an xdist worker: the controller built what it could
        return
    _build_firmware()


class _SkippedModule(pytest.Module):
    reason = ""

    def collect(self):
        pytest.skip(self.reason, allow_module_level=True)


def pytest_pycollect_makemodule(module_path, parent):
    target = FIRMWARE_MODULES.get(module_path.stem)
    from octogripper_ros.emulated.paths import firmware_dir

    outputs = FIRMWARE_BUILDS.get(target or "", ())
    built = all((firmware_dir() / "build" / name).exists() for name in outputs)
    if target is None or built or firmware_required():
        return None
    module = _SkippedModule.from_parent(parent, path=module_path)
    module.reason = _firmware_missing.get(target) or (
        f"firmware tests skipped: no firmware/build ({target}); they need {FIRMWARE_DEBS} "
        "and `make firmware-emulator`"
    )
    return module


# A test parametrized over boards or ports names what its firmware half needs by the value.
FIRMWARE_PARAMS = {"firmware": "all", "firmware_core": "host"}


def _skip_firmware_params(items: list[pytest.Item]) -> None:
    """Tests parametrized over both boards (test_board_conformance: "firmware") or both ports of
    the contact detector (test_contact_table: "firmware_core"): the firmware half skips when its
    build cannot be made, the Python half runs."""
    from octogripper_ros.emulated.paths import firmware_dir

    if firmware_required():
        return
    for value, target in FIRMWARE_PARAMS.items():
        if all((firmware_dir() / "build" / n).exists() for n in FIRMWARE_BUILDS[target]):
            continue
        reason = _firmware_missing.get(target) or (
            f"firmware tests skipped: they need {FIRMWARE_DEBS} and `make firmware-emulator`"
        )
        for item in items:
            callspec = getattr(item, "callspec", None)
            if callspec is not None and value in callspec.params.values():
                item.add_marker(pytest.mark.skip(reason=reason))
