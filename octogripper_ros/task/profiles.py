"""Gripper profiles: one YAML file holds a TaskConfig and a ContactConfig.

    description: free text
    task:    {TaskConfig fields}
    contact: {ContactConfig fields}

Missing fields keep their defaults; unknown ones are errors. The node may also pass an already
parsed mapping (e.g. from ROS parameters) to `profile_from_dict`; flat dotted keys such as
"task.wrap_kpa" are accepted there too.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

from octogripper_ros.settings import SettingsError
from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactConfig
from octogripper_ros.yaml_file import YamlFileError, read_yaml, shown

_SECTIONS = ("task", "contact")


def _nest(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """Accept {"task": {...}} and {"task.wrap_kpa": ...}; reject anything else."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if not isinstance(key, str):
            raise SettingsError("keys must be strings", str(key), source)
        section, dot, name = key.partition(".")
        if section == "description" and not dot:
            out[section] = value
            continue
        if section not in _SECTIONS:
            raise SettingsError(
                f"unknown key (expected description, {', '.join(_SECTIONS)})", key, source
            )
        if dot:
            out.setdefault(section, {})[name] = value
        elif value is None:
            out.setdefault(section, {})
        elif isinstance(value, Mapping):
            out.setdefault(section, {}).update(value)
        else:
            raise SettingsError(f"expected a mapping, got {type(value).__name__}", key, source)
    return out


def profile_from_dict(
    data: Mapping[str, Any] | None, source: str = "<profile>"
) -> tuple[TaskConfig, ContactConfig]:
    """Build (TaskConfig, ContactConfig) from a parsed profile; a SettingsError names the
    source and the dotted field."""
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise SettingsError(
            f"expected a mapping at the top, got {type(data).__name__}", source=source
        )
    nested = _nest(data, source)
    if "description" in nested and not isinstance(nested["description"], str):
        raise SettingsError("expected a string", "description", source)
    try:
        task = TaskConfig.from_dict(nested.get("task"), "task")
        contact = ContactConfig.from_dict(nested.get("contact"), "contact")
    except SettingsError as exc:
        raise SettingsError(exc.problem, exc.field, source) from None
    return task, contact


def flat_parameters(task: TaskConfig, contact: ContactConfig) -> dict[str, Any]:
    """{"task.wrap_kpa": 250.0, ..., "contact.seal_drop_kpa": 4.0, ...}: ROS parameter names
    and values (tuples as lists) to declare; `profile_from_dict` reads the same shape back."""
    out: dict[str, Any] = {}
    for section, cfg in (("task", task), ("contact", contact)):
        for f in fields(cfg):
            value = getattr(cfg, f.name)
            out[f"{section}.{f.name}"] = list(value) if isinstance(value, tuple) else value
    return out


def load_profile(path: str | Path) -> tuple[TaskConfig, ContactConfig]:
    """Read a profile YAML file (yaml_file.read_yaml: hostile files refused in one line);
    raises SettingsError naming the file (and field) on a bad one."""
    try:
        data = read_yaml(path)
    except YamlFileError as exc:
        raise SettingsError(exc.problem, source=shown(path)) from None
    return profile_from_dict(data, shown(path))
