"""task_node's parameters, and the profile (task and contact settings) they choose."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from ..model.errors import ModelError
from ..model.geometry import Design
from ..model.wrap import best_pressure_kpa
from ..parameters import Param
from ..resources import config_file, missing_name
from ..settings import SettingsError
from ..task import ContactConfig, TaskConfig, load_profile
from ..yaml_file import shown

PARAMS = [
    Param("profile", "alpha_4_5", "gripper profile: name in config/profiles or a YAML path"),
    Param("grip_timeout_s", 30.0, "longest a grip call waits for held/failed", 1.0, 600.0),
    Param("tick_rate_hz", 50.0, "rate of the machine's timeouts and timed phases", 5.0, 1000.0),
    Param("link_timeout_s", 1.0, "no pressure for this long = link lost", 0.05, 10.0),
    Param(
        "ambient_pressure_pa", 101325.0, "subtracted from readings to get gauge", 50000.0, 120000.0
    ),
    Param("joy_bend_button", 0, "Joy button index that bends (held)", 0, 63),
    Param("joy_suction_button", 1, "Joy button index that sucks (held)", 0, 63),
    Param(
        "object_radius_mm",
        0.0,
        "wrap at the pressure where most suckers touch an object of "
        "this radius (model level 4); 0 = the profile's wrap_kpa",
        0.0,
        10000.0,
    ),
]


def wrap_for_object(task: TaskConfig, radius_mm: float) -> TaskConfig:
    """The profile with its wrap pressure chosen by the actuator model for this object, on the
    profile's own arm."""
    try:
        kpa = best_pressure_kpa(Design(alpha_deg=task.arm_taper_deg), radius_mm)
    except ModelError as exc:
        raise SettingsError(f"parameter 'object_radius_mm': {exc}") from exc
    if kpa > task.max_inflation_kpa:
        raise SettingsError(
            f"parameter 'object_radius_mm': wrapping it takes {kpa:.0f} kPa, above the "
            f"profile's max_inflation_kpa {task.max_inflation_kpa:.0f}"
        )
    return replace(task, wrap_kpa=round(kpa, 1))


def named_profile(name_or_path: str) -> tuple[TaskConfig, ContactConfig]:
    """The profile config/profiles/<name>.yaml, or the one at a YAML path; SettingsError naming
    the file if there is none (naming the profiles there are) or it is bad."""
    path = config_file("profiles", name_or_path)
    if missing := missing_name("profiles", name_or_path):
        raise SettingsError(missing, source=shown(path))
    return load_profile(path)


def task_profile(values: dict[str, Any]) -> tuple[TaskConfig, ContactConfig]:
    """The profile the parameters name, its wrap pressure chosen for `object_radius_mm` if
    set; SettingsError names the parameter at fault."""
    try:
        task, contact = named_profile(values["profile"])
    except SettingsError as exc:
        raise SettingsError(f"parameter 'profile': {exc}") from exc
    if values["object_radius_mm"] > 0:
        task = wrap_for_object(task, values["object_radius_mm"])
    return task, contact
