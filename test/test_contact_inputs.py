"""Contact detector: what only a Python caller can send, the configuration, and a property over
arbitrary input (seeded, deterministic, no sleeps). Bad samples, clock jumps and detection are
the shared table's (test_contact_table.py) and test_contact.py's."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from octogripper_ros.settings import SettingsError
from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEventKind,
    ContactState,
)
from octogripper_ros.task.contact_evidence import EvidenceRun

SEALED, LOST, READY = ContactEventKind.SEALED, ContactEventKind.LOST, ContactEventKind.READY


# ---- input hygiene --------------------------------------------------------------------------
def test_values_that_are_not_numbers_and_times_that_are_not_finite_are_refused():
    # What only a Python caller can send (the board's times are whole ms); the rest of input
    # hygiene (NaN/inf/out-of-range values, repeated and backward times) is the shared table's.
    det = ContactDetector()
    det.start(0.0)
    for args in ((0.001, None), (0.001, "x"), (math.nan, -60.0), (math.inf, -60.0)):
        assert det.update(*args) is None
    assert det.stats.rejected_nonfinite == 4 and det.stats.accepted == 0
    assert det.update(0.001, -60.0) is None and det.stats.accepted == 1


# ---- configuration --------------------------------------------------------------------------
def test_defaults_valid_and_from_dict_roundtrip():
    cfg = ContactConfig.from_dict({"seal_drop_kpa": 5, "direct_seal": False})
    assert cfg.seal_drop_kpa == 5.0 and isinstance(cfg.seal_drop_kpa, float)
    assert cfg.direct_seal is False
    assert ContactConfig.from_dict(None) == ContactConfig()


@pytest.mark.parametrize(
    "field,value",
    [
        ("seal_drop_kpa", 0.0),
        ("seal_drop_kpa", math.nan),
        ("lost_drop_kpa", 4.0),  # not below seal_drop_kpa: no hysteresis
        ("seal_debounce_samples", 0),
        ("seal_debounce_s", -0.001),
        ("settle_window_s", 0.0),
        ("open_max_kpa", 5.0),
        ("direct_seal_kpa", -10.0),
        ("learn_timeout_s", 0.2),
        ("max_valid_kpa", -200.0),
        ("baseline_tau_s", math.inf),
    ],
)
def test_config_validation_names_field(field, value):
    with pytest.raises(SettingsError, match=field) as info:
        ContactConfig(**{field: value})
    assert info.value.field == f"ContactConfig.{field}"


@pytest.mark.parametrize(
    "data,field",
    [
        ({"seal_drp_kpa": 4.0}, "seal_drp_kpa"),
        ({"seal_drop_kpa": "4"}, "seal_drop_kpa"),
        ({"seal_debounce_samples": 2.5}, "seal_debounce_samples"),
        ({"seal_debounce_samples": True}, "seal_debounce_samples"),
        ({"lost_drop_kpa": 9.0}, "lost_drop_kpa"),
    ],
)
def test_from_dict_errors_name_field(data, field):
    with pytest.raises(SettingsError) as info:
        ContactConfig.from_dict(data, "contact")
    assert info.value.field == f"contact.{field}"
    assert f"contact.{field}" in str(info.value)


# ---- property: arbitrary input never breaks the detector --------------------------------------
segments = st.lists(
    st.tuples(
        st.one_of(st.sampled_from([0.0, -60.0, -80.0, -70.0, -64.0]), st.floats(-110.0, 110.0)),
        st.integers(1, 400),  # samples in the segment
        st.sampled_from([0.001, 0.01]),  # sampling period
        st.sampled_from(["clean", "nan", "inf", "backwards", "restart"]),  # what goes wrong
    ),
    max_size=12,
)


@settings(max_examples=150, deadline=None)
@given(segments=segments, seed=st.integers(0, 2**16), noise=st.sampled_from([0.0, 0.3, 2.0]))
def test_any_input_keeps_events_consistent(segments, seed, noise):
    rng = np.random.default_rng(seed)
    det = ContactDetector()
    det.start(0.0)
    t = 0.0
    kinds: list[ContactEventKind | None] = []  # None: a restart
    for level, n, period, trouble in segments:
        if trouble == "restart":
            det.start(t)
            kinds.append(None)  # a restart begins a new alternation
        for i in range(n):
            t += period
            bad = i % 17 == 5
            if bad and trouble == "nan":
                assert det.update(t, math.nan) is None
            elif bad and trouble == "inf":
                assert det.update(math.inf, level) is None
            elif bad and trouble == "backwards":
                assert det.update(t - 0.05, level) is None
            ev = det.update(t, level + noise * rng.standard_normal())
            assert det.state in set(ContactState)
            if ev is not None:
                assert ev.kind in set(ContactEventKind) and ev.evidence
                assert math.isfinite(ev.t) and ev.onset_t <= ev.t
                kinds.append(ev.kind)
    # Sealed and lost alternate: never two seals without a lost between (within one start).
    state = None
    for k in kinds:
        if k is None:
            state = None
        elif k is SEALED:
            assert state is not SEALED
            state = SEALED
        elif k is LOST:
            assert state is SEALED
            state = LOST


def test_time_debounce_of_one_period_needs_two_samples_despite_float_rounding() -> None:
    # k/1000 - (k-1)/1000 < 0.001 for many k: a 1 ms debounce must still count as met (through
    # the detector: the table's one_period_debounce_decides_on_the_second_sample).
    run_ = EvidenceRun()  # the debounce every decision of the detector runs through
    hits = [run_.extend(k / 1000, -70.0, True, 2, 0.001) for k in (8, 9)]
    assert hits == [False, True]
    assert (9 / 1000 - 8 / 1000) < 0.001  # the rounding this guards against
