"""Simulated gripper: simulated board + driver + task node.

ros2 launch octogripper_ros sim.launch.py [scene:=sheet|empty|slip|<path.yaml>]
    [gripper:=alpha_4_5|alpha_9] [namespace:=left]
ros2 service call /grip std_srvs/srv/Trigger      # the default scene: the paper's sheet task
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import LifecycleNode, Node


def generate_launch_description() -> LaunchDescription:
    share = Path(get_package_share_directory("octogripper_ros"))
    namespace = LaunchConfiguration("namespace")
    gripper = LaunchConfiguration("gripper")
    taper = PythonExpression(["9.0 if '", gripper, "' == 'alpha_9' else 4.5"])
    link = PythonExpression(["'/tmp/octogripper_sim/' + ('", namespace, "'.strip('/') or 'board')"])
    return LaunchDescription(
        [
            DeclareLaunchArgument("scene", default_value="sheet", description="scene name or path"),
            DeclareLaunchArgument(
                "gripper",
                default_value="alpha_4_5",
                description="alpha_4_5 or alpha_9 (board and task profile)",
            ),
            DeclareLaunchArgument("namespace", default_value="", description="gripper namespace"),
            Node(
                package="octogripper_ros",
                executable="sim_board_node",
                name="octogripper_sim_board",
                namespace=namespace,
                output="screen",
                parameters=[
                    {"scene": LaunchConfiguration("scene"), "gripper": gripper, "link_path": link}
                ],
            ),
            LifecycleNode(  # configures and activates itself (autostart)
                package="octogripper_ros",
                executable="driver_node",
                name="octogripper_driver",
                namespace=namespace,
                output="screen",
                parameters=[
                    str(share / "config" / "driver.yaml"),
                    {"port": link, "arm_taper_deg": taper},
                ],
            ),
            Node(
                package="octogripper_ros",
                executable="task_node",
                name="octogripper_task",
                namespace=namespace,
                output="screen",
                parameters=[str(share / "config" / "task.yaml"), {"profile": gripper}],
            ),
        ]
    )
