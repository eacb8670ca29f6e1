"""The gripper in RViz: its URDF through robot_state_publisher, the arm_shape marker, the phase.

ros2 launch octogripper_ros display.launch.py [gripper:=alpha_4_5|alpha_9] [sim:=true]
    [namespace:=left] [rviz:=true]

robot_state_publisher turns the driver's joint_states into TF, so the model curls as the arm
inflates; sim:=true also starts sim.launch.py (same gripper and namespace; then
`ros2 service call /start_task std_srvs/srv/Trigger`). The xacro's prefix is the namespace's
(`left/` for namespace:=left), so the model's base link is the driver's frame_id. RViz's fixed
frame is `octogripper` (rviz/octogripper.rviz): with a namespace, set it to <namespace>/octogripper.
"""

import xacro
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, IncludeLaunchDescription, OpaqueFunction
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from octogripper_ros.nodes.lifecycle_launch import share_file


def bring_up(context, *args, **kwargs):
    arg = lambda name: LaunchConfiguration(name).perform(context)  # noqa: E731
    namespace, gripper = arg("namespace"), arg("gripper")
    prefix = f"{namespace.strip('/')}/" if namespace.strip("/") else ""
    description = xacro.process_file(
        share_file("urdf", "octogripper.urdf.xacro"),
        mappings={"gripper": gripper, "prefix": prefix},
    ).toxml()
    actions = [
        Node(
            package="robot_state_publisher",
            executable="robot_state_publisher",
            namespace=namespace,
            output="screen",
            parameters=[{"robot_description": description}],
        ),
        Node(
            package="octogripper_ros",
            executable="phase_marker_node",
            namespace=namespace,
            output="screen",
        ),
    ]
    if arg("rviz").lower() in ("true", "1", "yes"):
        actions.append(
            Node(
                package="rviz2",
                executable="rviz2",
                namespace=namespace,
                arguments=["-d", share_file("rviz", "octogripper.rviz")],
                output="screen",
            )
        )
    if arg("sim").lower() in ("true", "1", "yes"):
        actions.append(
            IncludeLaunchDescription(
                PythonLaunchDescriptionSource(share_file("launch", "sim.launch.py")),
                launch_arguments={"gripper": gripper, "namespace": namespace}.items(),
            )
        )
    return actions


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "gripper", default_value="alpha_4_5", description="alpha_4_5 or alpha_9"
            ),
            DeclareLaunchArgument("namespace", default_value="", description="gripper namespace"),
            DeclareLaunchArgument(
                "sim", default_value="false", description="also start sim.launch.py"
            ),
            DeclareLaunchArgument("rviz", default_value="true", description="start RViz"),
            OpaqueFunction(function=bring_up),
        ]
    )
