"""Hardware bring-up: the driver on a real board, as a managed (lifecycle) node.

ros2 launch octogripper_ros driver.launch.py port:=/dev/ttyUSB0 [namespace:=left]
    [autostart:=false]   # leave configure/activate to `ros2 lifecycle` or a lifecycle manager
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode
from launch_ros.parameter_descriptions import ParameterValue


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
                "autostart",
                default_value="true",
                description="the driver configures (retrying until the port opens) and activates",
            ),
            DeclareLaunchArgument(
                "params_file", default_value=str(share / "config" / "driver.yaml")
            ),
            # The node's own autostart (not launch_ros's) so that configure is retried until
            # the port can be opened; its transitions are still visible to launch as events.
            LifecycleNode(
                package="octogripper_ros",
                executable="driver_node",
                name="octogripper_driver",
                namespace=LaunchConfiguration("namespace"),
                parameters=[
                    LaunchConfiguration("params_file"),
                    {
                        "port": LaunchConfiguration("port"),
                        "vacuum_port": LaunchConfiguration("vacuum_port"),
                        "autostart": ParameterValue(
                            LaunchConfiguration("autostart"), value_type=bool
                        ),
                    },
                ],
                output="screen",
            ),
        ]
    )
