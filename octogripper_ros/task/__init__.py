"""ROS-free task core: the contact detector and the grip-task state machine.

Nothing here imports rclpy; the task node wires it to topics and services.
"""

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEvent,
    ContactEventKind,
    ContactRule,
    ContactState,
    DetectorStats,
)
from octogripper_ros.task.core import TaskCore
from octogripper_ros.task.events import (
    Action,
    ArmResult,
    CallArm,
    Decision,
    DriverFault,
    Finished,
    Flow,
    LinkLost,
    LinkRestored,
    Log,
    Outcome,
    Phase,
    PhaseChanged,
    Pressures,
    Reason,
    SetInflation,
    SetVacuum,
    TaskRequest,
    Vent,
)
from octogripper_ros.task.machine import TaskMachine, TaskStatus
from octogripper_ros.task.profiles import flat_parameters, load_profile, profile_from_dict

__all__ = [
    "Action",
    "ArmResult",
    "CallArm",
    "ContactConfig",
    "ContactDetector",
    "ContactEvent",
    "ContactEventKind",
    "ContactRule",
    "ContactState",
    "Decision",
    "DetectorStats",
    "DriverFault",
    "Finished",
    "Flow",
    "LinkLost",
    "LinkRestored",
    "Log",
    "Outcome",
    "Phase",
    "PhaseChanged",
    "Pressures",
    "Reason",
    "SetInflation",
    "SetVacuum",
    "TaskConfig",
    "TaskCore",
    "TaskMachine",
    "TaskRequest",
    "TaskStatus",
    "Vent",
    "flat_parameters",
    "load_profile",
    "profile_from_dict",
]
