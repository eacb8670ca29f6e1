"""driver_node's parameters: declarations, the settings they build, when a change applies."""

from __future__ import annotations

import errno
import os
from typing import Any

from ..hardware import SIM_PORT, HardwareSettings, SimSettings
from ..link import LinkSettings, describe_open_error
from ..safety import HARD_CAP_INFLATION_KPA, EnvelopeError, SafetyEnvelope
from ..sim.grippers import FILL_TIME_S, gripper_params
from ..sim.scene import SceneError, load_scene
from .common import Change, Param, ParameterError, coerce

CONFIGURE, LIVE, STARTUP = Change.CONFIGURE, Change.LIVE, Change.STARTUP

PARAMS = [
    Param(
        "port",
        "sim",
        "serial port of the board with the regulator ('sim' = simulated)",
        change=CONFIGURE,
    ),
    Param(
        "vacuum_port",
        "",
        "serial port of a separate vacuum board ('' = same as port)",
        change=CONFIGURE,
    ),
    Param("baud", 115200, "serial baud rate", 1200, 4_000_000, change=CONFIGURE),
    Param(
        "publish_rate_hz",
        100.0,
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
        250.0,
        "largest inflation setpoint accepted, kPa gauge "
        "(lowered at once while configured; raised only at configure)",
        1.0,
        HARD_CAP_INFLATION_KPA,
        change=LIVE,
    ),
    # Ranges end at the reference firmware's own ceilings: a board refuses a looser LIM.
    Param(
        "ramp_kpa_per_s",
        2000.0,
        "fastest rise of the inflation setpoint",
        1.0,
        5000.0,
        change=CONFIGURE,
    ),
    Param(
        "max_dwell_s", 120.0, "longest time the arm may stay inflated", 1.0, 120.0, change=CONFIGURE
    ),
    Param(
        "vacuum_level_kpa",
        -80.0,
        "vacuum commanded by set_vacuum true, kPa gauge",
        -90.0,
        -5.0,
        change=CONFIGURE,
    ),
    Param(
        "watchdog_timeout_ms",
        500.0,
        "board vents if the host is silent this long",
        50.0,
        10000.0,
        change=CONFIGURE,
    ),
    Param("heartbeat_period_s", 0.1, "host heartbeat period", 0.01, 2.0, change=CONFIGURE),
    Param("ack_timeout_s", 0.2, "time to wait for each answer", 0.005, 5.0, change=CONFIGURE),
    Param("retries", 2, "resends of an unanswered request", 0, 10, change=CONFIGURE),
    Param(
        "reconnect_period_s",
        0.5,
        "pause between attempts to (re)open the port",
        0.05,
        30.0,
        change=CONFIGURE,
    ),
    Param(
        "board_model_prefix",
        "octoboard",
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
        "sim_scene",
        "sheet",
        "scene of the simulated board (name in config/scenes or path)",
        change=CONFIGURE,
    ),
    Param(
        "sim_gripper",
        "alpha_4_5",
        "gripper the simulated board plays",
        choices=tuple(FILL_TIME_S),
        change=CONFIGURE,
    ),
    Param(
        "sim_noise_kpa",
        0.3,
        "simulated sensor noise (standard deviation)",
        0.0,
        10.0,
        change=CONFIGURE,
    ),
    Param(
        "sim_link_path",
        "",
        "where the simulated board's pty appears ('' = temporary path)",
        change=CONFIGURE,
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
        "sim_seed",
        -1,
        "seed of the simulated sensor noise (-1 = random)",
        -1,
        2**31 - 1,
        change=CONFIGURE,
    ),
    Param(
        "sim_leak_per_s",
        0.0,
        "simulated inflation leak, share of pressure lost per s",
        0.0,
        10.0,
        change=CONFIGURE,
    ),
]
SPECS = {spec.name: spec for spec in PARAMS}


def hardware_settings(v: dict[str, Any]) -> HardwareSettings:
    """Build and cross-check the hardware settings; raise ParameterError naming the culprit."""
    try:
        envelope = SafetyEnvelope(
            max_inflation_kpa=v["max_inflation_kpa"],
            min_vacuum_kpa=min(-80.0, v["vacuum_level_kpa"]),
            ramp_kpa_per_s=v["ramp_kpa_per_s"],
            max_dwell_s=v["max_dwell_s"],
        )
    except EnvelopeError as exc:
        raise ParameterError(f"parameter {exc}") from exc
    if v["heartbeat_period_s"] * 1000.0 >= v["watchdog_timeout_ms"] / 2:
        raise ParameterError(
            "parameter 'heartbeat_period_s' must be under half of 'watchdog_timeout_ms'"
        )
    if v["vacuum_port"] and v["vacuum_port"] == v["port"] and v["port"] != SIM_PORT:
        raise ParameterError("parameter 'vacuum_port' names the same port as 'port'; leave it ''")
    sim = None
    if SIM_PORT in (v["port"], v["vacuum_port"]):
        try:
            scene = load_scene(v["sim_scene"])
        except SceneError as exc:
            raise ParameterError(f"parameter 'sim_scene': {exc}") from exc
        except UnicodeDecodeError:
            raise ParameterError(
                f"parameter 'sim_scene': {v['sim_scene']} is not a text file (not UTF-8)"
            ) from None
        sim = SimSettings(
            scene, gripper_params(v["sim_gripper"]), v["sim_noise_kpa"], v["sim_link_path"]
        )
    link = LinkSettings(
        port=v["port"],
        baud=v["baud"],
        ack_timeout_s=v["ack_timeout_s"],
        retries=v["retries"],
        heartbeat_period_s=v["heartbeat_period_s"],
        reconnect_period_s=v["reconnect_period_s"],
        telemetry_hz=v["publish_rate_hz"],
        expected_model_prefix=v["board_model_prefix"],
    )
    return HardwareSettings(
        port=v["port"],
        vacuum_port=v["vacuum_port"],
        link=link,
        envelope=envelope,
        vacuum_level_kpa=v["vacuum_level_kpa"],
        watchdog_ms=v["watchdog_timeout_ms"],
        sim=sim,
    )


def port_problem(port: str) -> str:
    """Why `port` cannot be opened ('' if it can be tried), found without opening it: opening a
    serial port resets many boards, and the link opens it for real right after."""
    if not port or port == SIM_PORT:
        return ""
    if not os.path.exists(port):
        return describe_open_error(port, FileNotFoundError(errno.ENOENT, "No such file"))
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


def frame_id(value: str, namespace: str) -> str:
    """The frame_id to stamp: as set, or <namespace>/octogripper (two grippers, two frames)."""
    if value:
        return value
    ns = namespace.strip("/")
    return f"{ns}/octogripper" if ns else "octogripper"


def parameter_refusal(values: dict[str, Any], new: dict[str, Any], configured_as: str) -> str:
    """Why a `ros2 param set` of `new` must be refused ('' to accept): a type or range error,
    a change that cannot apply in this state, or a combination `hardware_settings` rejects."""
    candidate = dict(values)
    for name, value in new.items():
        if name not in SPECS:
            continue  # rclpy's own (use_sim_time): rclpy checks them
        try:
            candidate[name] = coerce(SPECS[name], value)
        except ParameterError as exc:
            return str(exc)
        if why := change_refusal(name, values[name], candidate[name], configured_as):
            return why
    try:
        hardware_settings(candidate)
    except ParameterError as exc:
        return str(exc)
    return ""
