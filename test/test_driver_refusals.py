"""Honest refusals: a value the driver refuses is refused by name and rule, and nothing else is.

- Every value inside a parameter's declared range is taken, or refused naming that parameter
  (`-p max_inflation_kpa:=15.0` was refused as "dwell_threshold_kpa=20.0 is outside its allowed
  range", a parameter that does not exist).
- `frame_id` follows the ROS name rules (a space, a newline, a leading '/', 100 KB were stamped).
- `port` must be a serial port: a directory, /dev/null, a FIFO or a regular file fail configure
  with the reason (they configured and went active); a missing one lists the ports present.
- `sim_scene` naming a directory says so (it said "does not exist").
"""

from __future__ import annotations

import os
import re
import socket
from pathlib import Path
from typing import Any

import pytest
from helpers import wait_until
from lifecycle_helpers import RosoutLog, change_state, get_state, set_parameter
from rclpy.node import Node
from ros_helpers import overrides, ros_context, spinning

from octogripper_ros.link import (
    SerialTransport,
    TransportError,
    not_a_serial_port,
    present_ports,
)
from octogripper_ros.nodes.driver_node import DriverNode
from octogripper_ros.nodes.driver_params import (
    PARAMS,
    frame_id_problem,
    port_problem,
    settings_from,
)
from octogripper_ros.parameters import Param
from octogripper_ros.settings import SettingsError
from octogripper_ros.sim.scene import SceneError, load_scene

DEFAULTS = {spec.name: spec.default for spec in PARAMS}
DRIVER = "/octogripper_driver"


def inside(spec: Param) -> list[Any]:
    """Values inside the declared range: both ends and points between."""
    assert spec.low is not None and spec.high is not None
    kind = type(spec.default)
    points = [spec.low, spec.high, *(spec.low + (spec.high - spec.low) * f for f in (0.1, 0.5))]
    return sorted({kind(v) for v in points})


RANGED = [
    pytest.param(spec, value, id=f"{spec.name}={value!r}")
    for spec in PARAMS
    if spec.low is not None and spec.high is not None
    for value in inside(spec)
]


@pytest.mark.parametrize("spec, value", RANGED)
def test_a_value_inside_its_range_is_taken_or_refused_naming_that_parameter(
    spec: Param, value: Any
) -> None:
    try:
        settings_from({**DEFAULTS, spec.name: value})
    except SettingsError as exc:
        assert f"'{spec.name}'" in str(exc), str(exc)


def test_every_maximum_in_its_range_is_taken_its_dwell_threshold_following() -> None:
    for kpa in (1.0, 15.0, 20.0, 39.9, 40.0, 300.0):
        envelope = settings_from({**DEFAULTS, "max_inflation_kpa": kpa}).hardware.envelope
        assert envelope.max_inflation_kpa == kpa
        assert envelope.dwell_threshold_kpa == min(20.0, kpa / 2)


def test_a_cross_check_says_both_values_and_the_rule() -> None:
    with pytest.raises(SettingsError) as info:
        settings_from({**DEFAULTS, "watchdog_timeout_ms": 150.0})
    assert str(info.value) == (
        "parameter 'heartbeat_period_s' (0.1 s) must be under half of 'watchdog_timeout_ms' "
        "(150.0 ms): one lost heartbeat must not trip the board's watchdog"
    )


@pytest.mark.parametrize(
    "value", ["left hand", "left\nhand", "/octogripper", "octogripper/", "a//b", "1st", "é", "-x"]
)
def test_a_frame_id_against_the_ros_name_rules_is_refused_by_name(value: str) -> None:
    why = frame_id_problem(value)
    assert why.startswith(f"parameter 'frame_id' = {value!r} is not a frame name")
    with pytest.raises(SettingsError, match="'frame_id'"):
        settings_from({**DEFAULTS, "frame_id": value})


def test_a_huge_frame_id_is_refused_quoting_only_its_start() -> None:
    why = frame_id_problem("a" * 100_000)
    assert "'aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa'... (100000 characters)" in why
    assert len(why) < 300
    assert frame_id_problem("a" * 255) == "" and frame_id_problem("a" * 256) != ""


@pytest.mark.parametrize("value", ["", "octogripper", "left/octogripper", "_x/y_2", "A1"])
def test_a_frame_name_is_taken(value: str) -> None:
    assert frame_id_problem(value) == ""


def test_frame_id_is_checked_at_start_up_and_when_set() -> None:
    with ros_context() as context, pytest.raises(SettingsError, match="'frame_id'"):
        DriverNode(context=context, parameter_overrides=overrides(frame_id="left hand"))
    with ros_context() as context:
        driver = DriverNode(context=context, parameter_overrides=overrides(autostart=False))
        user = Node("user", context=context)
        try:
            with spinning(context, driver, user):
                ok, why = set_parameter(user, DRIVER, "frame_id", "/left_hand")
                assert not ok and "'frame_id' = '/left_hand' is not a frame name" in why
                assert driver.values["frame_id"] == ""  # unchanged
                assert set_parameter(user, DRIVER, "frame_id", "left_hand") == (True, "")
        finally:
            driver.destroy_node()
            user.destroy_node()


def not_serial(kind: str, tmp_path: Path) -> str:
    """A path of `kind` that is no serial port."""
    path = tmp_path / kind
    if kind == "directory":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "regular file":
        path.write_text("not a port\n")
    elif kind == "socket":
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(path))
        server.close()
    else:
        return "/dev/null"
    return str(path)


KINDS = {
    "directory": "a directory",
    "fifo": "a FIFO",
    "regular file": "a regular file",
    "socket": "a socket",
    "/dev/null": "a 'mem' character device",
}


@pytest.mark.parametrize("kind", KINDS)
def test_a_path_that_is_no_serial_port_is_named_for_what_it_is(kind: str, tmp_path: Path) -> None:
    port = not_serial(kind, tmp_path)
    expected = f"{port} is {KINDS[kind]}, not a serial port (a tty): check the 'port' parameter"
    assert not_a_serial_port(port) == expected
    assert port_problem(port) == expected
    with pytest.raises(TransportError, match="not a serial port"):  # a reconnect says it too
        SerialTransport(port, 115200).open()


def test_a_pty_and_a_missing_path_are_left_to_opening(tmp_path: Path) -> None:
    master, slave = os.openpty()
    try:
        assert not_a_serial_port(os.ttyname(slave)) == ""
    finally:
        os.close(master)
        os.close(slave)
    assert not_a_serial_port(str(tmp_path / "none")) == ""


def test_a_missing_port_lists_the_ports_that_are_present(tmp_path: Path) -> None:
    why = port_problem(str(tmp_path / "ttyUSB9"))
    found = ", ".join(present_ports()) or "none"
    assert f"does not exist (ports present: {found})" in why


@pytest.mark.ros
@pytest.mark.parametrize("kind", ["directory", "/dev/null", "fifo", "regular file"])
def test_configure_on_a_path_that_is_no_serial_port_fails_with_the_reason(
    kind: str, tmp_path: Path
) -> None:
    port = not_serial(kind, tmp_path)
    with ros_context() as context:
        driver = DriverNode(
            context=context, parameter_overrides=overrides(port=port, autostart=False)
        )
        user = Node("user", context=context)
        log = RosoutLog(user, "octogripper_driver")
        try:
            with spinning(context, driver, user):
                assert not change_state(user, DRIVER, "configure")
                assert get_state(user, DRIVER) == "unconfigured"
                wait_until(lambda: log.matching("not a serial port"), 3.0, "the reason logged")
                assert f"configure failed: {port} is {KINDS[kind]}" in log.matching("configure")[0]
        finally:
            driver.close()
            driver.destroy_node()
            user.destroy_node()


def test_a_scene_that_is_a_directory_or_no_file_is_named_for_what_it_is(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match=re.escape(f"{tmp_path}: is a directory, not a file")):
        load_scene(str(tmp_path))  # no '.yaml': it was looked up as <dir>.yaml, "missing"
    os.mkfifo(tmp_path / "fifo.yaml")
    with pytest.raises(SceneError, match=r"fifo\.yaml: is a FIFO"):
        load_scene(str(tmp_path / "fifo.yaml"))
    with pytest.raises(SceneError, match=r"none\.yaml: does not exist"):
        load_scene(str(tmp_path / "none.yaml"))
    with pytest.raises(SettingsError, match=r"'sim_scene': scene file .* is a directory"):
        settings_from({**DEFAULTS, "sim_scene": str(tmp_path)})
