"""Gripper profiles: the shipped YAML files load, and bad files fail naming file and field."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from octogripper_ros.settings import SettingsError
from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactConfig
from octogripper_ros.task.profiles import (
    flat_parameters,
    load_profile,
    profile_from_dict,
)

PROFILES = Path(__file__).resolve().parent.parent / "config" / "profiles"


def test_alpha_4_5_is_the_sheet_task():
    task, contact = load_profile(PROFILES / "alpha_4_5.yaml")
    assert task == TaskConfig()  # the defaults are the sheet task on this gripper
    assert contact == ContactConfig()


def test_alpha_9_heavier_slower():
    task, contact = load_profile(PROFILES / "alpha_9.yaml")
    assert task.wrap_kpa == 170.0  # best curved-surface pressure for alpha = 9 deg
    assert task.arm_taper_deg == 9.0  # the arm it drives, for the model (wrap, max_effort)
    assert task.wrap_s >= 1.2 + 0.11  # its measured full-bend time
    assert task.wrap_timeout_s > task.wrap_s
    assert task.seal_settle_s > TaskConfig().seal_settle_s
    assert contact.lost_debounce_s > ContactConfig().lost_debounce_s


def test_every_field_is_spelled_out_in_the_shipped_profiles():
    import yaml

    for path in PROFILES.glob("*.yaml"):
        data = yaml.safe_load(path.read_text())
        assert set(data["task"]) == set(TaskConfig.__dataclass_fields__), path
        assert set(data["contact"]) == set(ContactConfig.__dataclass_fields__), path


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text,field,words",
    [
        ("task:\n  wrap_kpa: 400\n", "task.wrap_kpa", "max_inflation_kpa"),
        ("task:\n  wrap_kpa: high\n", "task.wrap_kpa", "expected a number"),
        ("task:\n  lift_sec: 2\n", "task.lift_sec", "unknown field"),
        ("task:\n  hold_vacuum_on: [arm_failed, nap]\n", "task.hold_vacuum_on[1]", "nap"),
        ("task:\n  wrap_s: 9\n", "task.wrap_timeout_s", "longer than wrap_s"),
        ("contact:\n  lost_drop_kpa: 5\n", "contact.lost_drop_kpa", "hysteresis"),
        ("contact:\n  seal_debounce_samples: 1.5\n", "contact.seal_debounce_samples", "integer"),
        ("contact: 3\n", "contact", "mapping"),
        ("gripper:\n  a: 1\n", "gripper", "unknown key"),
        ("description: 5\n", "description", "string"),
    ],
)
def test_bad_profile_names_file_and_field(tmp_path, text, field, words):
    path = write(tmp_path, text)
    with pytest.raises(SettingsError) as info:
        load_profile(path)
    err = info.value
    assert isinstance(err, SettingsError) and isinstance(err, ValueError)
    assert err.field == field and err.source == str(path)
    assert str(err).startswith(f"{path}: {field}: ") and words in str(err)


def test_unreadable_and_malformed_files(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(SettingsError, match=r"nope\.yaml: does not exist"):
        load_profile(missing)
    with pytest.raises(SettingsError, match=r"bad\.yaml: not valid YAML"):
        load_profile(write(tmp_path, "task: [unclosed\n"))
    with pytest.raises(SettingsError, match=r"bad\.yaml: expected a mapping at the top"):
        load_profile(write(tmp_path, "- 1\n- 2\n"))


def test_empty_file_and_sections_give_defaults(tmp_path):
    assert load_profile(write(tmp_path, "")) == (TaskConfig(), ContactConfig())
    assert load_profile(write(tmp_path, "task:\ncontact:\n")) == (TaskConfig(), ContactConfig())


def test_flat_dotted_keys_as_from_ros_parameters():
    task, contact = profile_from_dict(
        {"task.wrap_kpa": 170, "contact.seal_drop_kpa": 5.0, "task.lift_service": "arm/lift"},
        "ros parameters",
    )
    assert task.wrap_kpa == 170.0 and task.lift_service == "arm/lift"
    assert contact.seal_drop_kpa == 5.0
    with pytest.raises(SettingsError, match=r"^ros parameters: task\.wrap_kpa: "):
        profile_from_dict({"task.wrap_kpa": -1}, "ros parameters")


def test_task_config_validation_names_field():
    cases: list[tuple[dict[str, Any], str]] = [  # wrong on purpose: any type
        ({"attach_timeout_s": 0.0}, "attach_timeout_s"),
        ({"lift_s": -1.0}, "lift_s"),
        ({"wrap_reached_fraction": 1.5}, "wrap_reached_fraction"),
        ({"lift_service": "arm lift"}, "lift_service"),
        ({"release_s": float("nan")}, "release_s"),
        ({"arm_taper_deg": 0.4}, "arm_taper_deg"),
        ({"arm_taper_deg": 20.1}, "arm_taper_deg"),
    ]
    for kwargs, field in cases:
        with pytest.raises(SettingsError, match=field) as info:
            TaskConfig(**kwargs)
        assert info.value.field == f"TaskConfig.{field}"


def test_flat_parameters_roundtrip():
    task, contact = load_profile(PROFILES / "alpha_9.yaml")
    flat = flat_parameters(task, contact)
    assert flat["task.wrap_kpa"] == 170.0
    assert flat["task.hold_vacuum_on"] == ["arm_failed", "arm_timeout", "wrap_timeout"]
    assert all(v is not None for v in flat.values())  # every value is a valid ROS parameter
    assert profile_from_dict(flat, "params") == (task, contact)
