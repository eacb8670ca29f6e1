"""Launch-file wiring shared by launch/*.launch.py (imported only there: launch and launch_ros
come with a ROS install): the driver's lifecycle, the recorder, installed files.

The recommended way to bring up driver_node from a launch file: the node's own `autostart`
false, and launch drives the lifecycle with ChangeState events. launch then sees every
transition as it happens (a handler registered on the driver's transitions cannot miss the
ones autostart made before launch subscribed), and it configures only when the port is there:
for a simulated board, once that board says its link exists (no start-up race, no ERROR).

    driver = LifecycleNode(..., parameters=[..., {"autostart": False}])
    actions = [driver, *drive_lifecycle(driver)]                 # configure at process start
    actions = [board, driver, *drive_lifecycle(driver, ready=(board, "simulated board ("))]

`managed_driver` is that for driver_node itself (the shipped launch files use it).

A configure that fails (the port cannot be opened yet) is retried after `retry_s`, then twice as
long each time up to RETRY_MAX_S, until the driver's process ends; the driver is activated
once, the first time it reaches inactive (a later deactivate stays deactivated).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import lifecycle_msgs.msg
from ament_index_python.packages import get_package_share_directory
from launch.actions import EmitEvent, OpaqueFunction, RegisterEventHandler, TimerAction
from launch.event_handlers import OnProcessExit, OnProcessIO, OnProcessStart
from launch.events import matches_action
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState

PACKAGE = "octogripper_ros"
CONFIGURE = lifecycle_msgs.msg.Transition.TRANSITION_CONFIGURE
ACTIVATE = lifecycle_msgs.msg.Transition.TRANSITION_ACTIVATE
RETRY_MAX_S = 30.0


def share_file(*parts: str) -> str:
    """A file installed under share/octogripper_ros."""
    return str(Path(get_package_share_directory(PACKAGE), *parts))


def _change(driver: Any, transition: int) -> EmitEvent:
    return EmitEvent(
        event=ChangeState(lifecycle_node_matcher=matches_action(driver), transition_id=transition)
    )


def drive_lifecycle(
    driver: Any, ready: tuple[Any, str] | None = None, retry_s: float = 1.0
) -> list[RegisterEventHandler]:
    """Configure the driver when it starts (or when process `ready[0]` prints `ready[1]`),
    retry a failed configure, activate once it is inactive."""
    if ready is None:
        start: RegisterEventHandler = RegisterEventHandler(
            OnProcessStart(target_action=driver, on_start=[_change(driver, CONFIGURE)])
        )
    else:
        process, text = ready
        said: list[bool] = []

        def on_output(event: Any) -> list[EmitEvent] | None:
            if said or text not in event.text.decode(errors="replace"):
                return None
            said.append(True)
            return [_change(driver, CONFIGURE)]

        start = RegisterEventHandler(
            OnProcessIO(target_action=process, on_stdout=on_output, on_stderr=on_output)
        )
    failures: list[bool] = []
    retries: list[TimerAction] = []  # the one waiting, if any
    exited: list[bool] = []

    def again(context: Any) -> list[TimerAction]:
        # 1, 2, 4 ... 30 s: a board that is not plugged in costs a line now and then, not
        # one a second (launch_ros logs each failed transition as an ERROR).
        if exited:
            return []
        failures.append(True)
        period = min(retry_s * 2 ** (len(failures) - 1), RETRY_MAX_S)
        retries[:] = [TimerAction(period=period, actions=[_change(driver, CONFIGURE)])]
        return retries

    def reset(context: Any) -> None:
        failures.clear()

    def stop_retrying(event: Any, context: Any) -> None:
        # The driver is gone (a lifecycle shutdown, a crash): a retry would wait for its
        # change_state service forever and keep launch from ending.
        exited.append(True)
        for timer in retries:
            timer.cancel()

    def after_configure(goal: str, entities: list[Any], once: bool = False) -> Any:
        return RegisterEventHandler(
            OnStateTransition(
                target_lifecycle_node=driver,
                start_state="configuring",
                goal_state=goal,
                entities=entities,
                handle_once=once,
            )
        )

    return [
        start,
        RegisterEventHandler(OnProcessExit(target_action=driver, on_exit=stop_retrying)),
        after_configure("unconfigured", [OpaqueFunction(function=again)]),  # FAILURE: retry
        after_configure("inactive", [OpaqueFunction(function=reset)]),
        after_configure("inactive", [_change(driver, ACTIVATE)], once=True),
    ]


def recorder(namespace: str, record: str) -> list[Any]:
    """`record:=PATH`: recorder_node beside the gripper (same namespace), or nothing."""
    if not record:
        return []
    return [
        Node(
            package=PACKAGE,
            executable="recorder_node",
            name="octogripper_recorder",
            namespace=namespace,
            output="screen",
            parameters=[{"path": os.path.abspath(record)}],
        )
    ]


def managed_driver(
    namespace: str,
    parameters: list[Any],
    ready: tuple[Any, str] | None = None,
    manage: bool = True,
) -> list[Any]:
    """driver_node as a LifecycleNode with autostart false, and (unless `manage` is false: a
    lifecycle manager's job then) launch driving its lifecycle as drive_lifecycle says."""
    driver = LifecycleNode(
        package=PACKAGE,
        executable="driver_node",
        name="octogripper_driver",
        namespace=namespace,
        output="screen",
        parameters=[*parameters, {"autostart": False}],
    )
    return [driver, *(drive_lifecycle(driver, ready) if manage else [])]
