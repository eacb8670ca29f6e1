"""Every bad configuration stops a node before it touches hardware, naming the culprit."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import rclpy
from helpers import checkout_env
from rclpy.context import Context
from rclpy.node import Node
from ros_helpers import overrides, ros_context

from octogripper_ros.nodes import driver_node, sim_board_node, task_node
from octogripper_ros.parameters import Param
from octogripper_ros.settings import SettingsError

ROOT = Path(__file__).resolve().parents[1]
NODES: dict[str, tuple[type[Node], list[Param]]] = {
    "driver": (driver_node.DriverNode, driver_node.PARAMS),
    "task": (task_node.TaskNode, task_node.PARAMS),
    "sim_board": (sim_board_node.SimBoardNode, sim_board_node.PARAMS),
}


def bad_values(spec: Param) -> list[object]:
    """Values of the wrong type, and just outside the declared range."""
    wrong_type = 1.5 if isinstance(spec.default, str | bool) else "not-a-number"
    out: list[object] = [wrong_type]
    if spec.low is not None and spec.high is not None:
        step = 1 if isinstance(spec.default, int) and not isinstance(spec.default, bool) else 0.5
        out += [type(spec.default)(spec.low - step), type(spec.default)(spec.high + step)]
    if spec.choices:
        out.append("no-such-choice")
    return out


CASES = [
    pytest.param(node, spec.name, value, id=f"{node}.{spec.name}={value!r}")
    for node, (_cls, params) in NODES.items()
    for spec in params
    for value in bad_values(spec)
]


@pytest.mark.parametrize("node, name, value", CASES)
def test_every_parameter_out_of_range_or_of_the_wrong_type_is_refused(
    node: str, name: str, value: object
) -> None:
    cls = NODES[node][0]
    with ros_context() as context, pytest.raises(SettingsError, match=f"'{name}'"):
        cls(context=context, parameter_overrides=overrides(**{name: value}))


def run_driver(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "octogripper_ros.nodes.driver_node", "--ros-args", *args],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_bad_value_in_a_parameter_file_names_the_parameter_in_one_line(tmp_path: Path) -> None:
    params = tmp_path / "driver.yaml"
    params.write_text("/**:\n  ros__parameters:\n    max_inflation_kpa: 900.0\n")
    result = run_driver("--params-file", str(params))
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and "max_inflation_kpa" in errors[0]


def test_malformed_yaml_parameter_file_is_refused_in_one_line_naming_the_file(
    tmp_path: Path,
) -> None:
    params = tmp_path / "broken.yaml"
    params.write_text("/**:\n  ros__parameters:\n    port: [unclosed\n")
    result = run_driver("--params-file", str(params))
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0, result.stderr  # one line, no traceback
    assert "broken.yaml" in result.stderr and "line 4" in result.stderr


def test_a_key_in_a_parameter_file_that_matches_no_parameter_stops_the_node(
    tmp_path: Path,
) -> None:
    params = tmp_path / "typo.yaml"
    params.write_text("/**:\n  ros__parameters:\n    max_inflaton_kpa: 100.0\n")
    result = run_driver("--params-file", str(params))
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0, result.stderr
    assert "'max_inflaton_kpa'" in result.stderr and "'max_inflation_kpa'" in result.stderr


@pytest.mark.parametrize(
    "node, typo, closest",
    [
        ("driver", "max_inflaton_kpa", "max_inflation_kpa"),
        ("task", "grip_timeout", "grip_timeout_s"),
        ("sim_board", "scnee", "scene"),
    ],
)
def test_an_unknown_parameter_is_refused_naming_the_closest_declared_one(
    node: str, typo: str, closest: str
) -> None:
    cls = NODES[node][0]
    with ros_context() as context, pytest.raises(SettingsError) as caught:
        cls(context=context, parameter_overrides=overrides(**{typo: 1.0}))
    assert f"'{typo}'" in str(caught.value) and f"did you mean '{closest}'" in str(caught.value)


def test_the_gripper_action_parameters_are_known_to_the_task_node() -> None:
    with ros_context() as context:
        task_node.TaskNode(
            context=context, parameter_overrides=overrides(feedback_rate_hz=30.0)
        ).destroy_node()


@pytest.mark.parametrize("node, file", [("driver", "driver.yaml"), ("task", "task.yaml")])
def test_the_shipped_parameter_files_set_only_declared_parameters(node: str, file: str) -> None:
    args = ["node", "--ros-args", "--params-file", str(ROOT / "config" / file)]
    context = Context()
    rclpy.init(context=context, args=args)
    try:
        extra = overrides(autostart=False) if node == "driver" else []
        NODES[node][0](context=context, parameter_overrides=extra).destroy_node()
    finally:
        context.try_shutdown()


def test_a_binary_scene_or_profile_file_is_refused_in_one_line(tmp_path: Path) -> None:
    blob = tmp_path / "blob.yaml"
    blob.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    with ros_context() as context, pytest.raises(SettingsError, match="not a text file"):
        driver_node.DriverNode(context=context, parameter_overrides=overrides(sim_scene=str(blob)))
    with ros_context() as context, pytest.raises(SettingsError, match="not a text file"):
        task_node.TaskNode(context=context, parameter_overrides=overrides(profile=str(blob)))
    with ros_context() as context, pytest.raises(SettingsError, match="not a text file"):
        sim_board_node.SimBoardNode(context=context, parameter_overrides=overrides(scene=str(blob)))


def test_malformed_scene_file_is_refused_naming_the_file(tmp_path: Path) -> None:
    scene = tmp_path / "bad_scene.yaml"
    scene.write_text("object: {surface: [smooth\n")
    with ros_context() as context, pytest.raises(SettingsError, match=r"bad_scene\.yaml"):
        driver_node.DriverNode(context=context, parameter_overrides=overrides(sim_scene=str(scene)))


def test_missing_scene_file_is_refused_naming_the_file() -> None:
    with ros_context() as context, pytest.raises(SettingsError, match=r"nowhere\.yaml"):
        driver_node.DriverNode(
            context=context, parameter_overrides=overrides(sim_scene="/nowhere.yaml")
        )


def test_malformed_profile_is_refused_naming_the_file(tmp_path: Path) -> None:
    profile = tmp_path / "bad_profile.yaml"
    profile.write_text("task: {lift_s: [1\n")
    with ros_context() as context, pytest.raises(SettingsError, match=r"bad_profile\.yaml"):
        task_node.TaskNode(context=context, parameter_overrides=overrides(profile=str(profile)))


def test_a_number_beyond_float_range_on_the_command_line_says_why() -> None:
    # rcl reads -p max_inflation_kpa:=1e400 as the text '1e400' (strtod overflows)
    with ros_context() as context, pytest.raises(SettingsError) as caught:
        driver_node.DriverNode(context=context, parameter_overrides=overrides(baud="1e400"))
    assert "'baud'" in str(caught.value) and "beyond the largest number" in str(caught.value)


def test_a_scene_name_that_is_no_string_is_refused_quoted_short(tmp_path: Path) -> None:
    scene = tmp_path / "named.yaml"
    scene.write_text(f"name: [{', '.join(['x'] * 5000)}]\n")
    with ros_context() as context, pytest.raises(SettingsError) as caught:
        driver_node.DriverNode(context=context, parameter_overrides=overrides(sim_scene=str(scene)))
    assert "'name' must be a string" in str(caught.value) and len(str(caught.value)) < 250
