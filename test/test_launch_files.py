"""Every executable, parameter and file a launch file names exists (the installed layout is
checked in test_package_layout), and the shipped launch files drive the driver's lifecycle
themselves (autostart false + ChangeState)."""

from __future__ import annotations

import ast
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from launch_files import (
    LAUNCH_FILES,
    LAUNCH_SOURCES,
    ROOT,
    declared_arguments,
    share_files,
    started,
    used_arguments,
)

from octogripper_ros.nodes import (
    driver_params,
    gripper_action,
    phase_marker_node,
    recorder_node,
    sim_board_node,
    task_params,
)

OUR_PARAMS = {
    "driver_node": driver_params.PARAMS,
    "task_node": [*task_params.PARAMS, *gripper_action.ACTION_PARAMS],
    "sim_board_node": sim_board_node.PARAMS,
    "recorder_node": recorder_node.PARAMS,
    "phase_marker_node": phase_marker_node.PARAMS,
}
ALL = [item for path in LAUNCH_SOURCES for item in started(path)]


def console_scripts() -> set[str]:
    setup = (ROOT / "setup.py").read_text(encoding="utf-8")
    return set(re.findall(r'f?"([\w-]+) = \{?PACKAGE\}?\.', setup))


def test_the_launch_files_start_something() -> None:
    names = {p.name for p in LAUNCH_FILES}
    assert names >= {"sim.launch.py", "driver.launch.py", "display.launch.py"}
    assert all(any(i.launch_file == p.name for i in ALL) for p in LAUNCH_FILES)


@pytest.mark.parametrize("item", ALL, ids=lambda i: f"{i.launch_file}:{i.executable}")
def test_every_node_a_launch_file_starts_exists_with_the_parameters_it_sets(item) -> None:
    if item.package == "octogripper_ros":
        assert item.executable in console_scripts(), f"{item.executable} is no entry point"
        declared = {p.name for p in OUR_PARAMS[item.executable]}
        assert item.parameter_names <= declared, item.parameter_names - declared
    else:
        root = ET.parse(ROOT / "package.xml").getroot()
        assert item.package in {e.text for e in root.iter("exec_depend")}, item.package
    for parts in item.parameter_files:
        assert (ROOT / Path(*parts)).is_file(), parts


def test_every_file_a_launch_file_names_is_in_the_source_tree() -> None:
    for path in LAUNCH_FILES:
        for parts in share_files(ast.parse(path.read_text(encoding="utf-8"))):
            assert (ROOT.joinpath(*parts)).is_file(), (path.name, parts)


def test_every_argument_read_is_declared_and_every_declared_one_is_read() -> None:
    for path in LAUNCH_FILES:
        declared, used = set(declared_arguments(path)), used_arguments(path)
        assert used == declared, (path.name, used ^ declared)


def test_the_driver_is_a_lifecycle_node_driven_by_launch_not_by_autostart() -> None:
    shared = ROOT / "octogripper_ros" / "nodes" / "lifecycle_launch.py"
    (node,) = [i for i in started(shared) if i.executable == "driver_node"]
    assert node.kind == "LifecycleNode" and node.parameter_names == {"autostart"}
    assert '{"autostart": False}' in shared.read_text(encoding="utf-8")
    for path in LAUNCH_FILES:
        drivers = [i for i in started(path) if i.executable == "driver_node"]
        assert all(i.kind == "managed_driver" for i in drivers), path.name
    assert {i.launch_file for i in ALL if i.kind == "managed_driver"} == {
        "sim.launch.py",
        "driver.launch.py",
    }


def test_sim_launch_lists_every_scene_and_takes_an_object_radius() -> None:
    args = declared_arguments(ROOT / "launch" / "sim.launch.py")
    assert "SCENES" in args["scene"]  # built from config/scenes, so none can be missing
    text = (ROOT / "launch" / "sim.launch.py").read_text(encoding="utf-8")
    assert 'glob(\n        "*.yaml"' in text or '.glob("*.yaml")' in text
    assert {"object_radius_mm", "record", "link_path", "gripper_action"} <= set(args)


def test_every_shipped_launch_takes_record() -> None:
    shared = [i.executable for i in ALL if i.launch_file == "lifecycle_launch.py"]
    assert set(shared) == {"recorder_node", "driver_node"}
    for name in ("sim.launch.py", "driver.launch.py"):
        assert "record" in declared_arguments(ROOT / "launch" / name)
        text = (ROOT / "launch" / name).read_text(encoding="utf-8")
        assert 'recorder(namespace, arg("record"))' in text or "recorder(namespace, record)" in text
