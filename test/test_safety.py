"""The envelope refuses what is unsafe and leaves the rest alone."""

import math

import hypothesis_profiles  # noqa: F401 - settings for make mutants
import pytest
from hypothesis import given
from hypothesis import strategies as st

from octogripper_ros.safety import (
    HARD_CAP_INFLATION_KPA,
    DwellMonitor,
    EnvelopeError,
    RampLimiter,
    SafetyEnvelope,
)


def test_inflation_inside_is_accepted_outside_refused_with_reason() -> None:
    env = SafetyEnvelope(max_inflation_kpa=200.0)
    assert env.check_inflation(150.0) == 150.0
    with pytest.raises(EnvelopeError, match="max_inflation"):
        env.check_inflation(201.0)
    with pytest.raises(EnvelopeError, match="hard cap"):
        env.check_inflation(HARD_CAP_INFLATION_KPA + 1)
    with pytest.raises(EnvelopeError, match="below 0"):
        env.check_inflation(-1.0)
    with pytest.raises(EnvelopeError, match="finite"):
        env.check_inflation(math.nan)


def test_vacuum_limits() -> None:
    env = SafetyEnvelope()
    assert env.check_vacuum(-80.0) == -80.0
    with pytest.raises(EnvelopeError):
        env.check_vacuum(-85.0)
    with pytest.raises(EnvelopeError):
        env.check_vacuum(5.0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"max_inflation_kpa": 301.0},
        {"max_inflation_kpa": 0.0},
        {"min_vacuum_kpa": -95.0},
        {"ramp_kpa_per_s": -1.0},
        {"max_dwell_s": math.inf},
    ],
)
def test_envelope_itself_is_validated_and_names_the_field(kwargs: dict) -> None:
    with pytest.raises(EnvelopeError, match=next(iter(kwargs))):
        SafetyEnvelope(**kwargs)


@given(st.lists(st.tuples(st.floats(0, 300), st.floats(0.0, 0.1)), min_size=1, max_size=50))
def test_ramp_never_rises_faster_than_its_rate(steps: list[tuple[float, float]]) -> None:
    ramp = RampLimiter(500.0)
    now, last = 0.0, 0.0
    ramp.step(0.0, now)
    for target, dt in steps:
        now += dt
        value = ramp.step(target, now)
        assert value - last <= 500.0 * dt + 1e-9
        assert value <= max(target, last) + 1e-9
        last = value


def test_ramp_vents_at_once() -> None:
    ramp = RampLimiter(100.0, value=200.0)
    ramp.step(200.0, 0.0)
    assert ramp.step(0.0, 0.001) == 0.0


def test_dwell_trips_only_after_the_limit_and_resets_when_vented() -> None:
    mon = DwellMonitor(SafetyEnvelope(max_dwell_s=2.0))
    assert not mon.exceeded(100.0, 0.0)
    assert not mon.exceeded(100.0, 1.9)
    assert mon.exceeded(100.0, 2.1)
    assert not mon.exceeded(0.0, 2.2)
    assert not mon.exceeded(100.0, 3.0)


def test_ramp_reset_starts_again_from_zero() -> None:
    ramp = RampLimiter(100.0)
    ramp.step(50.0, 0.0)
    ramp.step(50.0, 1.0)
    ramp.reset()
    assert ramp.value == 0.0
    assert ramp.step(50.0, 5.0) == 0.0  # no time has passed since the reset
    assert ramp.step(50.0, 5.1) == pytest.approx(10.0)


@pytest.mark.parametrize(
    "field, ok, bad",
    [
        ("max_inflation_kpa", [0.5, HARD_CAP_INFLATION_KPA], [0.0, HARD_CAP_INFLATION_KPA + 1e-9]),
        ("min_vacuum_kpa", [-90.0, -0.5], [-90.0 - 1e-9, 0.0]),
        ("ramp_kpa_per_s", [0.5, 1e5], [0.0, 1e5 + 1e-6]),
        ("max_dwell_s", [0.5, 3600.0], [0.0, 3600.0 + 1e-6]),
        ("dwell_threshold_kpa", [0.0, 249.5], [-1e-9, 250.0]),
    ],
)
def test_envelope_bounds_are_exact(field: str, ok: list[float], bad: list[float]) -> None:
    extra = {"dwell_threshold_kpa": 0.0} if field == "max_inflation_kpa" else {}
    for value in ok:
        assert getattr(SafetyEnvelope(**extra, **{field: value}), field) == value
    for value in bad:
        with pytest.raises(EnvelopeError, match=field):
            SafetyEnvelope(**extra, **{field: value})


def test_vacuum_messages_and_the_zero_boundary() -> None:
    env = SafetyEnvelope()
    assert env.check_vacuum(0.0) == 0.0 and env.check_vacuum(-80.0) == -80.0
    with pytest.raises(EnvelopeError, match=r"^vacuum setpoint 0\.5 kPa is above 0 \(gauge\)$"):
        env.check_vacuum(0.5)
    with pytest.raises(EnvelopeError, match=r"^vacuum setpoint nan is not a finite number$"):
        env.check_vacuum(math.nan)
    floor = r"^vacuum setpoint -80\.5 kPa is below the floor -80\.0 kPa$"
    with pytest.raises(EnvelopeError, match=floor):
        env.check_vacuum(-80.5)


def test_a_new_ramp_starts_at_zero_and_dwell_counts_only_above_its_threshold() -> None:
    assert RampLimiter(100.0).value == 0.0
    mon = DwellMonitor(SafetyEnvelope(max_dwell_s=2.0, dwell_threshold_kpa=20.0))
    assert not mon.exceeded(20.0, 0.0)  # at the threshold: not dwelling
    assert not mon.exceeded(20.0, 5.0)
    assert not mon.exceeded(21.0, 10.0)
    assert not mon.exceeded(21.0, 12.0)  # exactly max_dwell_s: not over it yet
    assert mon.exceeded(21.0, 12.001)


@pytest.mark.parametrize(
    "kpa, shown",
    [(-0.04, "-0.04"), (250.04, "250.04"), (1e308, "1e+308"), (250.00001000000003, "250.00001")],
)
def test_a_refusal_prints_the_value_as_received(kpa: float, shown: str) -> None:
    with pytest.raises(EnvelopeError) as caught:
        SafetyEnvelope(max_inflation_kpa=250.0).check_inflation(kpa)
    message = str(caught.value)
    assert f"setpoint {shown} kPa" in message and len(message) < 120


def test_the_hard_cap_itself_is_allowed() -> None:
    assert SafetyEnvelope(max_inflation_kpa=300.0).check_inflation(300.0) == 300.0


def test_values_are_shown_as_received_even_when_not_finite() -> None:
    from octogripper_ros.safety import shown

    assert shown(250.00000000006) == "250.0"  # float noise past the 9th decimal is not shown
    assert (shown(-0.04), shown(1e308), shown(math.inf), shown(math.nan)) == (
        "-0.04",
        "1e+308",
        "inf",
        "nan",
    )
