"""task_node's profile choice: an object's wrap pressure comes from the profile's own arm."""

from __future__ import annotations

import pytest

from octogripper_ros.model.geometry import Design
from octogripper_ros.model.wrap import best_pressure_kpa
from octogripper_ros.nodes.task_params import task_profile
from octogripper_ros.settings import SettingsError


def chosen_wrap_kpa(profile: str, radius_mm: float) -> float:
    task, _ = task_profile({"profile": profile, "object_radius_mm": radius_mm})
    return task.wrap_kpa


def test_an_object_is_wrapped_at_the_pressure_of_the_profiles_own_arm() -> None:
    # The paper's curved object (r = 260 mm): each arm curls onto it at its own pressure.
    on_9 = chosen_wrap_kpa("alpha_9", 260.0)
    on_4_5 = chosen_wrap_kpa("alpha_4_5", 260.0)
    assert on_9 == round(best_pressure_kpa(Design(alpha_deg=9.0), 260.0), 1)
    assert on_4_5 == round(best_pressure_kpa(Design(alpha_deg=4.5), 260.0), 1)
    assert abs(on_9 - on_4_5) > 5.0


def test_without_an_object_the_profiles_wrap_pressure_stands() -> None:
    assert chosen_wrap_kpa("alpha_9", 0.0) == 170.0


def test_an_object_too_tight_for_the_arm_names_the_parameter() -> None:
    with pytest.raises(SettingsError, match="object_radius_mm"):
        chosen_wrap_kpa("alpha_9", 1.0)
