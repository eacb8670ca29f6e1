"""What `ros2 param list` and `ros2 param describe` show of driver_node, held to a record.

driver_parameters.json was recorded from the driver of main faa4c77, before the board plug-ins
carried their own `sim_*` parameters (issue 21): each parameter's name, value (the default:
autostart is false, as the test starts the node), description, ranges and read-only flag, as
the parameter services answer them. A change to any of them changes the public ROS interface
and must show up here, on purpose.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from ros_helpers import call, overrides, ros_context, spinning

from octogripper_ros.nodes.driver_node import DriverNode

pytestmark = pytest.mark.ros

RECORD = Path(__file__).with_name("driver_parameters.json")
DRIVER = "/octogripper_driver"


def shown(descriptor: ParameterDescriptor, value: Any) -> dict[str, Any]:
    """One parameter as `ros2 param describe` and `ros2 param get` show it."""
    return {
        "name": descriptor.name,
        "value": value,
        "description": descriptor.description,
        "read_only": descriptor.read_only,
        "dynamic_typing": descriptor.dynamic_typing,
        "additional_constraints": descriptor.additional_constraints,
        "floating_point_range": [
            [r.from_value, r.to_value, r.step] for r in descriptor.floating_point_range
        ],
        "integer_range": [[r.from_value, r.to_value, r.step] for r in descriptor.integer_range],
    }


def shown_parameters(user: Node, node: str) -> list[dict[str, Any]]:
    """Every parameter of `node` through its parameter services, as `ros2 param` asks them."""
    listed = call(user, ListParameters, f"{node}/list_parameters", ListParameters.Request())
    names = sorted(listed.result.names)
    described = call(
        user, DescribeParameters, f"{node}/describe_parameters",
        DescribeParameters.Request(names=names),
    ).descriptors  # fmt: skip
    values = call(
        user, GetParameters, f"{node}/get_parameters", GetParameters.Request(names=names)
    ).values
    return [shown(d, parameter_value_to_python(v)) for d, v in zip(described, values, strict=True)]


def test_driver_node_shows_the_recorded_parameters() -> None:
    with ros_context() as context:
        driver = DriverNode(context=context, parameter_overrides=overrides(autostart=False))
        user = Node("param_cli", context=context)
        with spinning(context, driver, user):
            found = shown_parameters(user, DRIVER)
    recorded = json.loads(RECORD.read_text())
    assert [p["name"] for p in found] == [p["name"] for p in recorded]
    for mine, theirs in zip(found, recorded, strict=True):
        assert mine == theirs, mine["name"]
