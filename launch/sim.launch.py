"""Simulated gripper: simulated board + driver + task node (+ a recorder).

ros2 launch octogripper_ros sim.launch.py [scene:=sheet|...] [gripper:=alpha_4_5|alpha_9]
    [namespace:=left] [object_radius_mm:=260] [record:=run.mcap] [gripper_action:=gripper_cmd]
    [link_path:=/tmp/my_board]
ros2 service call /grip std_srvs/srv/Trigger      # the default scene: the paper's sheet task
(`ros2 launch octogripper_ros sim.launch.py --show-args` lists every scene.)

The board's link is a path of this launch's own (two launches never collide) unless link_path
says otherwise. The driver starts unconfigured (autostart false): launch configures it once the
board says its link exists, then activates it (nodes/lifecycle_launch.py).
"""

import os
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from octogripper_ros.nodes.lifecycle_launch import managed_driver, recorder, share_file
from octogripper_ros.nodes.task_params import task_profile

SCENES = sorted(
    p.stem
    for p in Path(get_package_share_directory("octogripper_ros"), "config", "scenes").glob("*.yaml")
)
BOARD_READY = "simulated board ("  # sim_board_node's line once its link exists


def bring_up(context, *args, **kwargs):
    arg = lambda name: LaunchConfiguration(name).perform(context)  # noqa: E731
    namespace, gripper, record = arg("namespace"), arg("gripper"), arg("record")
    # The task's wrap pressure (the profile's, or the model's for object_radius_mm) is the
    # joint_states octogripper_joint = 1, as for the gripper action's position.
    task, _contact = task_profile(
        {"profile": gripper, "object_radius_mm": float(arg("object_radius_mm"))}
    )
    link = arg("link_path") or (
        f"/tmp/octogripper_sim/launch_{os.getpid()}/{namespace.strip('/') or 'board'}"
    )
    board = Node(
        package="octogripper_ros",
        executable="sim_board_node",
        name="octogripper_sim_board",
        namespace=namespace,
        output="screen",
        parameters=[{"scene": arg("scene"), "gripper": gripper, "link_path": link}],
    )
    driver_parameters = [
        share_file("config", "driver.yaml"),
        {"port": link, "arm_taper_deg": task.arm_taper_deg, "wrap_kpa": task.wrap_kpa},
    ]
    task_node = Node(
        package="octogripper_ros",
        executable="task_node",
        name="octogripper_task",
        namespace=namespace,
        output="screen",
        parameters=[
            share_file("config", "task.yaml"),
            {
                "profile": gripper,
                "object_radius_mm": float(arg("object_radius_mm")),
                "gripper_action": arg("gripper_action"),
            },
        ],
    )
    driver = managed_driver(namespace, driver_parameters, ready=(board, BOARD_READY))
    actions = [board, *driver, task_node]
    actions += recorder(namespace, record)
    return actions


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "scene",
                default_value="sheet",
                description=f"scene: {' | '.join(SCENES)} (config/scenes) or a YAML path",
            ),
            DeclareLaunchArgument(
                "gripper",
                default_value="alpha_4_5",
                description="alpha_4_5 or alpha_9 (board and task profile)",
            ),
            DeclareLaunchArgument("namespace", default_value="", description="gripper namespace"),
            DeclareLaunchArgument(
                "object_radius_mm",
                default_value="0.0",
                description="> 0: wrap at the model's pressure for an object of this radius",
            ),
            DeclareLaunchArgument(
                "record",
                default_value="",
                description="record the run to this MCAP file ('' = no recording)",
            ),
            DeclareLaunchArgument(
                "gripper_action",
                default_value="gripper_cmd",
                description="the GripperCommand action's name (MoveIt: <controller>/gripper_cmd)",
            ),
            DeclareLaunchArgument(
                "link_path",
                default_value="",
                description="the simulated board's link ('' = one of this launch's own)",
            ),
            OpaqueFunction(function=bring_up),
        ]
    )
