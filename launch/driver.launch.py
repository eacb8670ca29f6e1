"""Hardware bring-up: the driver on a real board, as a managed (lifecycle) node (+ a recorder).

ros2 launch octogripper_ros driver.launch.py port:=/dev/ttyUSB0 [namespace:=left]
    [record:=run.mcap] [manage:=false]

The driver starts unconfigured (autostart false) and launch drives its lifecycle: configure at
start (retried after 1, 2, 4 ... 30 s while the port cannot be opened), then activate
(nodes/lifecycle_launch.py). manage:=false leaves configure/activate to `ros2 lifecycle` or a
lifecycle manager.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from octogripper_ros.nodes.lifecycle_launch import managed_driver, recorder, share_file


def bring_up(context, *args, **kwargs):
    arg = lambda name: LaunchConfiguration(name).perform(context)  # noqa: E731
    namespace, record = arg("namespace"), arg("record")
    manage = arg("manage").lower() in ("true", "1", "yes")
    parameters = [arg("params_file"), {"port": arg("port"), "vacuum_port": arg("vacuum_port")}]
    actions = managed_driver(namespace, parameters, manage=manage)
    actions += recorder(namespace, record)
    return actions


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "port", default_value="/dev/ttyUSB0", description="serial port of the board"
            ),
            DeclareLaunchArgument(
                "vacuum_port", default_value="", description="separate vacuum board ('' = same)"
            ),
            DeclareLaunchArgument("namespace", default_value="", description="gripper namespace"),
            DeclareLaunchArgument(
                "manage",
                default_value="true",
                description="launch configures and activates the driver (false: you do)",
            ),
            DeclareLaunchArgument(
                "record",
                default_value="",
                description="record the run to this MCAP file ('' = no recording)",
            ),
            DeclareLaunchArgument(
                "params_file",
                default_value=share_file("config", "driver.yaml"),
                description="the driver's parameter file",
            ),
            OpaqueFunction(function=bring_up),
        ]
    )
