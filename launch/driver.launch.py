"""Hardware bring-up: the driver on a real board.

ros2 launch octogripper_ros driver.launch.py port:=/dev/ttyUSB0 [namespace:=left]
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    share = Path(get_package_share_directory("octogripper_ros"))
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "port",
                default_value="/dev/ttyUSB0",
                description="serial port of the controller board",
            ),
            DeclareLaunchArgument(
                "vacuum_port",
                default_value="",
                description="separate vacuum board ('' = same board)",
            ),
            DeclareLaunchArgument("namespace", default_value="", description="gripper namespace"),
            DeclareLaunchArgument(
                "params_file", default_value=str(share / "config" / "driver.yaml")
            ),
            Node(
                package="octogripper_ros",
                executable="driver_node",
                name="octogripper_driver",
                namespace=LaunchConfiguration("namespace"),
                parameters=[
                    LaunchConfiguration("params_file"),
                    {
                        "port": LaunchConfiguration("port"),
                        "vacuum_port": LaunchConfiguration("vacuum_port"),
                    },
                ],
                output="screen",
            ),
        ]
    )
