"""The envelope refuses what is unsafe and leaves the rest alone."""

import math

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


@pytest.mark.parametrize(
    "kpa, shown",
    [(-0.04, "-0.04"), (250.04, "250.04"), (1e308, "1e+308"), (250.00001000000003, "250.00001")],
)
def test_a_refusal_prints_the_value_as_received(kpa: float, shown: str) -> None:
    with pytest.raises(EnvelopeError) as caught:
        SafetyEnvelope(max_inflation_kpa=250.0).check_inflation(kpa)
    message = str(caught.value)
    assert f"setpoint {shown} kPa" in message and len(message) < 120
