"""The one settings builder and the one error: every layer's settings come from plain mappings
the same way, and a bad value is refused in one line that names it."""

from __future__ import annotations

import pickle
from dataclasses import dataclass, field

import pytest

from octogripper_ros.settings import SettingsError, check, from_mapping


@dataclass(frozen=True)
class Inner:
    rate_hz: float = 10.0


@dataclass(frozen=True)
class Outer:
    name: str = "a"
    count: int = 1
    rate_hz: float = 5.0
    inner: Inner = field(default_factory=Inner)

    def __post_init__(self) -> None:
        check(self.count >= 0, "Outer.count", f"must be >= 0 (got {self.count})")


def test_the_text_names_source_field_and_problem_leaving_out_empty_parts() -> None:
    assert str(SettingsError("must be > 0", "task.wrap_kpa", "a.yaml")) == (
        "a.yaml: task.wrap_kpa: must be > 0"
    )
    assert str(SettingsError("does not exist", source="a.yaml")) == "a.yaml: does not exist"
    assert str(SettingsError("must be > 0", "wrap_kpa")) == "wrap_kpa: must be > 0"
    assert str(SettingsError("parameter 'port': no")) == "parameter 'port': no"


def test_a_field_is_shown_on_one_line_and_cut_short() -> None:
    error = SettingsError("unknown field", "a\nb" + "x" * 10_000)
    assert "\n" not in str(error) and len(str(error)) < 300


def test_an_error_survives_pickling_whole() -> None:
    error = pickle.loads(pickle.dumps(SettingsError("bad", "task.x", "f.yaml")))
    assert (error.problem, error.field, error.source, str(error)) == (
        "bad",
        "task.x",
        "f.yaml",
        "f.yaml: task.x: bad",
    )


def test_a_strict_mapping_refuses_a_key_that_names_no_field() -> None:
    with pytest.raises(SettingsError) as caught:
        from_mapping(Outer, {"count": 2, "cuont": 3}, "here")
    assert caught.value.field == "here.cuont" and "known fields: count" in str(caught.value)


def test_a_shared_mapping_takes_its_own_keys_and_leaves_the_others() -> None:
    values = {"name": "b", "rate_hz": 7, "baud": 9600, "port": "sim"}
    built = from_mapping(Outer, values, shared=True)
    assert built == Outer(name="b", rate_hz=7.0) and isinstance(built.rate_hz, float)


def test_a_prefix_names_the_keys_and_given_fields_are_not_looked_up() -> None:
    values = {"sim_name": "c", "sim_count": 4, "name": "not mine", "sim_inner": "ignored"}
    built = from_mapping(Outer, values, prefix="sim_", shared=True, inner=Inner(3.0))
    assert built == Outer(name="c", count=4, inner=Inner(3.0))


def test_a_wrong_type_names_the_key_it_came_from() -> None:
    with pytest.raises(SettingsError) as caught:
        from_mapping(Outer, {"sim_count": 1.5}, prefix="sim_", shared=True)
    assert str(caught.value) == "sim_count: expected an integer, got 1.5"


def test_a_validation_error_is_reanchored_to_where_the_value_came_from() -> None:
    with pytest.raises(SettingsError) as caught:
        from_mapping(Outer, {"sim_count": -1}, "p.yaml: outer", prefix="sim_", shared=True)
    assert str(caught.value) == "p.yaml: outer.sim_count: must be >= 0 (got -1)"


def test_no_mapping_at_all_is_refused_naming_where() -> None:
    with pytest.raises(SettingsError, match=r"^outer: expected a mapping, got list$"):
        from_mapping(Outer, [1], "outer")  # type: ignore[arg-type]
    assert from_mapping(Outer, None) == Outer()
