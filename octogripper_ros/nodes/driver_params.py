"""driver_node's parameters: declarations, the settings they build, when a change applies.

The driver declares its own parameters and those of every board plug-in (link/ports.py: each
carries the specs of the parameters it reads, such as the simulated board's `sim_*`), whichever
port it opens, so a parameters file may set them either way; it knows no board itself.
"""

from __future__ import annotations

import errno
import os
import re
from typing import Any

from ..driver_settings import DriverSettings, driver_settings
from ..hardware_types import HardwareSettings
from ..link import LinkSettings, describe_open_error, not_a_serial_port, present_ports
from ..link.ports import PORTS, PortRegistry
from ..parameters import Change, Param, coerce
from ..safety import HARD_CAP_INFLATION_KPA, SafetyEnvelope
from ..settings import SettingsError

CONFIGURE, LIVE, STARTUP = Change.CONFIGURE, Change.LIVE, Change.STARTUP
# Defaults come from the settings dataclasses: declared once, config/driver.yaml checked
# against them (test_driver_settings).
LINK, ENVELOPE, HARDWARE = LinkSettings(), SafetyEnvelope(), HardwareSettings()

DRIVER_PARAMS = [
    Param(
        "port",
        HARDWARE.port,
        "serial port of the board with the regulator ('sim' = simulated, 'emulated' = the "
        "reference firmware on an emulated MCU)",
        change=CONFIGURE,
    ),
    Param(
        "vacuum_port",
        HARDWARE.vacuum_port,
        "serial port of a separate vacuum board ('' = same as port)",
        change=CONFIGURE,
    ),
    Param("baud", LINK.baud, "serial baud rate", 1200, 4_000_000, change=CONFIGURE),
    Param(
        "publish_rate_hz",
        LINK.publish_rate_hz,
        "pressure telemetry and publish rate",
        1.0,
        2000.0,
        change=CONFIGURE,
    ),
    Param(
        "control_rate_hz",
        50.0,
        "rate of the setpoint ramp and dwell check",
        5.0,
        500.0,
        change=LIVE,
    ),
    Param(
        "max_inflation_kpa",
        ENVELOPE.max_inflation_kpa,
        "largest inflation setpoint accepted, kPa gauge "
        "(lowered at once while configured; raised only at configure)",
        1.0,
        HARD_CAP_INFLATION_KPA,
        change=LIVE,
    ),
    # Ranges end at the reference firmware's own ceilings: a board refuses a looser LIM.
    Param(
        "ramp_kpa_per_s",
        ENVELOPE.ramp_kpa_per_s,
        "fastest rise of the inflation setpoint",
        1.0,
        5000.0,
        change=CONFIGURE,
    ),
    Param(
        "max_dwell_s",
        ENVELOPE.max_dwell_s,
        "longest time the arm may stay inflated",
        1.0,
        120.0,
        change=CONFIGURE,
    ),
    Param(
        "vacuum_level_kpa",
        HARDWARE.vacuum_level_kpa,
        "vacuum commanded by set_vacuum true, kPa gauge",
        ENVELOPE.min_vacuum_kpa,  # the board's floor: deeper is refused on the wire
        -5.0,
        change=CONFIGURE,
    ),
    Param(
        "watchdog_timeout_ms",
        HARDWARE.watchdog_timeout_ms,
        "board vents if the host is silent this long",
        50.0,
        10000.0,
        change=CONFIGURE,
    ),
    Param(
        "heartbeat_period_s",
        LINK.heartbeat_period_s,
        "host heartbeat period",
        0.01,
        2.0,
        change=CONFIGURE,
    ),
    Param(
        "ack_timeout_s",
        LINK.ack_timeout_s,
        "time to wait for each answer",
        0.005,
        5.0,
        change=CONFIGURE,
    ),
    Param("retries", LINK.retries, "resends of an unanswered request", 0, 10, change=CONFIGURE),
    Param(
        "reconnect_period_s",
        LINK.reconnect_period_s,
        "pause between attempts to (re)open the port",
        0.05,
        30.0,
        change=CONFIGURE,
    ),
    Param(
        "board_model_prefix",
        LINK.board_model_prefix,
        "expected start of the board's identify answer",
        change=CONFIGURE,
    ),
    Param(
        "ambient_pressure_pa",
        101325.0,
        "added to gauge readings to publish absolute Pa",
        50000.0,
        120000.0,
        change=LIVE,
    ),
    Param(
        "pressure_variance_pa2",
        9.0e4,
        "variance reported with each reading",
        0.0,
        1.0e8,
        change=LIVE,
    ),
    Param(
        "frame_id", "", "frame_id of published messages ('' = <namespace>/octogripper)", change=LIVE
    ),
    Param(
        "autostart",
        True,
        "configure and activate at start-up (retrying configure until the port can be opened)",
    ),
    Param(
        "log_reminder_s",
        60.0,
        "a cause that persists is reminded in the log this often",
        1.0,
        3600.0,
        change=LIVE,
    ),
    Param(
        "arm_taper_deg",
        4.5,
        "taper angle of the arm, for the bend shape marker",
        0.5,
        20.0,
        change=CONFIGURE,
    ),
    Param("shape_rate_hz", 10.0, "rate of the arm_shape marker (0 = off)", 0.0, 50.0, change=LIVE),
    Param(
        "wrap_kpa",
        250.0,
        "inflation at which joint_states' octogripper_joint reads 1: the task profile's "
        "wrap pressure (the gripper action's position)",
        1.0,
        HARD_CAP_INFLATION_KPA,
        change=LIVE,
    ),
]


def with_boards(own: list[Param], registry: PortRegistry = PORTS) -> list[Param]:
    """The driver's own parameters, then every board plug-in's; ValueError if a plug-in's
    parameter is named like one of the driver's own."""
    boards = registry.parameters()
    names = {spec.name for spec in own}
    if clash := sorted(names & {spec.name for spec in boards}):
        raise ValueError(f"a board plug-in declares the driver's own parameter '{clash[0]}'")
    return [*own, *boards]


PARAMS = with_boards(DRIVER_PARAMS)  # the plug-ins are loaded here (entry points)
SPECS = {spec.name: spec for spec in PARAMS}


def settings_from(v: dict[str, Any]) -> DriverSettings:
    """The one typed settings object the parameters make; SettingsError names the culprit."""
    if why := frame_id_problem(v["frame_id"]):
        raise SettingsError(why)
    return driver_settings(v)


def port_problem(port: str) -> str:
    """Why `port` cannot be opened ('' if it can be tried), found without opening it: opening a
    serial port resets many boards, and the link opens it for real right after."""
    if not port or PORTS.serves(port):  # a board the driver starts itself
        return ""
    if not os.path.exists(port):
        missing = FileNotFoundError(errno.ENOENT, "No such file")
        return describe_open_error(port, missing, present_ports())
    if why := not_a_serial_port(port):
        return why
    if not os.access(port, os.R_OK | os.W_OK):
        return describe_open_error(port, PermissionError(errno.EACCES, "Permission denied"))
    return ""


def change_refusal(name: str, old: Any, new: Any, configured_as: str) -> str:
    """Why a new value cannot be taken now ('' if it can). `configured_as` is the driver's
    state while its port is open ('inactive'/'active'), '' while unconfigured."""
    spec = SPECS[name]
    if spec.change is STARTUP:
        return f"'{name}' is read at start-up only"
    if not configured_as or old == new:
        return ""
    if spec.change is CONFIGURE:
        return (
            f"'{name}' is read at configure and the driver is {configured_as}: "
            "deactivate and cleanup, set it, then configure"
        )
    if name == "max_inflation_kpa" and new > old:
        return (
            f"raising 'max_inflation_kpa' from {old!r} to {new!r} while {configured_as} is "
            "refused: lowering applies at once, raising only at configure "
            "(deactivate, cleanup, set it, configure)"
        )
    return ""


# A frame name as tf2 and the ROS name rules take it: '/'-separated parts of letters, digits and
# '_', none starting with a digit; no leading '/' (tf2 refuses one), none trailing, none doubled.
FRAME_ID = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*")
FRAME_ID_MAX = 255  # a ROS name's length limit
SHOWN_MAX = 40  # characters of a refused value quoted in a message


def frame_id_problem(value: str) -> str:
    """Why `value` cannot be the frame_id ('' = fine; '' itself means <namespace>/octogripper)."""
    if not value or (len(value) <= FRAME_ID_MAX and FRAME_ID.fullmatch(value)):
        return ""
    shown = (
        repr(value)
        if len(value) <= SHOWN_MAX
        else f"{value[:SHOWN_MAX]!r}... ({len(value)} characters)"
    )
    return (
        f"parameter 'frame_id' = {shown} is not a frame name: '/'-separated parts of letters, "
        f"digits and '_', none starting with a digit, no leading '/', at most {FRAME_ID_MAX} "
        "characters (or '' for <namespace>/octogripper)"
    )


def frame_id(value: str, namespace: str) -> str:
    """The frame_id to stamp: as set, or <namespace>/octogripper (two grippers, two frames)."""
    if value:
        return value
    ns = namespace.strip("/")
    return f"{ns}/octogripper" if ns else "octogripper"


def parameter_refusal(values: dict[str, Any], new: dict[str, Any], configured_as: str) -> str:
    """Why a `ros2 param set` of `new` must be refused ('' to accept): a type or range error,
    a change that cannot apply in this state, or a combination `settings_from` rejects."""
    candidate = dict(values)
    for name, value in new.items():
        if name not in SPECS:
            continue  # rclpy's own (use_sim_time): rclpy checks them
        try:
            candidate[name] = coerce(SPECS[name], value)
        except SettingsError as exc:
            return str(exc)
        if why := change_refusal(name, values[name], candidate[name], configured_as):
            return why
    try:
        settings_from(candidate)
    except SettingsError as exc:
        return str(exc)
    return ""
