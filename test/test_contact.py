"""Contact detector on synthetic vacuum signals (seeded, deterministic, no sleeps)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import known
from synthetic_vacuum import Step, first_order_levels, noise_trace, vacuum_trace

from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEvent,
    ContactEventKind,
    ContactState,
)

SEALED, LOST, READY = ContactEventKind.SEALED, ContactEventKind.LOST, ContactEventKind.READY


def feed(det: ContactDetector, t, kpa) -> list[ContactEvent]:
    events = []
    for ti, vi in zip(np.asarray(t).tolist(), np.asarray(kpa).tolist(), strict=True):
        ev = det.update(ti, vi)
        if ev is not None:
            events.append(ev)
    return events


def run(trace, config: ContactConfig | None = None) -> tuple[ContactDetector, list[ContactEvent]]:
    det = ContactDetector(config)
    det.start(trace.vacuum_on_t)
    keep = trace.t >= trace.vacuum_on_t
    return det, feed(det, trace.t[keep], trace.kpa[keep])


def random_scene(rng: np.random.Generator) -> dict:
    """A draw from the hardware's stated ranges."""
    return {
        "open_kpa": rng.uniform(-65.0, -50.0),
        "sealed_kpa": rng.uniform(-85.0, -72.0),
        "tau_pull_s": rng.uniform(0.2, 0.4),
        "tau_seal_s": rng.uniform(0.003, 0.015),  # transitions complete in ~10..50 ms
        "offset_kpa": rng.uniform(-1.0, 1.0),
    }


def seal_latencies(rate_hz: float, n: int, noise_kpa: float = 0.3) -> list[float]:
    rng = np.random.default_rng(1234)
    out = []
    for seed in range(n):
        tr = vacuum_trace(rate_hz, end_t=5.0, noise_kpa=noise_kpa, seed=seed, **random_scene(rng))
        _, events = run(tr)
        kinds = [e.kind for e in events]
        assert kinds == [READY, SEALED], (seed, [e.evidence for e in events])
        out.append(events[1].t - known(tr.seal_t))
    return out


# ---- detection latency ----------------------------------------------------------------------
def test_seal_latency_1khz():
    lat = np.array(seal_latencies(1000.0, 40))
    assert np.median(lat) <= 0.010, np.median(lat)
    assert lat.max() <= 0.020, lat.max()
    assert lat.min() > 0  # never before the seal


def test_seal_latency_100hz():
    lat = np.array(seal_latencies(100.0, 40))
    # Two samples of debounce at 10 ms plus up to one sample to cross: at most 3 periods.
    assert lat.max() <= 0.030 + 1e-9, lat.max()
    assert lat.min() > 0


def test_seal_found_on_noisy_line():
    # sigma = 2 kPa (bench upper end): threshold rises with the learned noise, seal still found.
    lat = np.array(seal_latencies(1000.0, 10, noise_kpa=2.0))
    assert lat.max() <= 0.040


def test_onset_estimate_close_to_truth():
    tr = vacuum_trace(1000.0, end_t=5.0, tau_seal_s=0.005, seed=3)
    _, events = run(tr)
    seal = events[-1]
    assert seal.kind is SEALED
    assert abs(seal.onset_t - known(tr.seal_t)) <= 0.003
    assert seal.latency_s == pytest.approx(seal.t - seal.onset_t)
    assert seal.delta_kpa < -4.0
    assert seal.samples >= 2
    assert seal.baseline_kpa == pytest.approx(-60.0, abs=1.0)
    assert "below the open level" in seal.evidence


# ---- false alarms ---------------------------------------------------------------------------
@pytest.mark.parametrize("rate_hz", [100.0, 1000.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_no_false_seal_on_noise(rate_hz, seed):
    n = 100_000
    tr = vacuum_trace(rate_hz, end_t=n / rate_hz, vacuum_on_t=0.0, seal_t=None, seed=seed)
    det, events = run(tr)
    assert [e.kind for e in events] == [READY]
    assert det.state is ContactState.OPEN


def test_no_false_seal_with_leak_drift_and_offset():
    # Open level creeps 0.2 kPa/s deeper for 60 s (12 kPa in all): the baseline must follow.
    tr = vacuum_trace(
        1000.0, end_t=60.0, vacuum_on_t=0.0, seal_t=None, drift_kpa_s=-0.2, offset_kpa=1.0, seed=5
    )
    det, events = run(tr)
    assert [e.kind for e in events] == [READY]
    assert det.baseline_kpa == pytest.approx(-60.0 - 12.0 + 1.0, abs=1.0)


def test_no_false_seal_noisy_line():
    tr = vacuum_trace(1000.0, end_t=100.0, vacuum_on_t=0.0, seal_t=None, noise_kpa=2.0, seed=11)
    det, events = run(tr)
    assert [e.kind for e in events] == [READY]
    assert det.noise_kpa == pytest.approx(2.0, rel=0.25)
    assert det.seal_threshold_kpa == pytest.approx(8.0, rel=0.25)


# ---- lost -----------------------------------------------------------------------------------
@pytest.mark.parametrize("rate_hz,bound_s", [(100.0, 0.05), (1000.0, 0.02)])
def test_lost_after_slip(rate_hz, bound_s):
    tr = vacuum_trace(rate_hz, end_t=6.0, seal_t=4.0, lost_t=5.0, seed=7)
    det, events = run(tr)
    # The rise criterion fires before the line is back: it then relearns the open level.
    assert [e.kind for e in events] == [READY, SEALED, LOST, READY]
    lost = events[2]
    assert 0 < lost.t - known(tr.lost_t) <= bound_s
    assert events[3].baseline_kpa == pytest.approx(-60.0, abs=0.5)
    assert lost.delta_kpa > 0  # rose above the sealed level
    assert det.state is ContactState.OPEN


def test_reseal_after_lost():
    t1 = vacuum_trace(1000.0, end_t=6.0, seal_t=4.0, lost_t=5.0, seed=8)
    det, events = run(t1)
    # Same line, re-attached 1 s later.
    t2 = vacuum_trace(
        1000.0, t0=6.0, end_t=8.0, vacuum_on_t=5.9, tau_pull_s=1e-3, seal_t=7.0, seed=9,
        open_kpa=-60.0,
    )  # fmt: skip
    events += feed(det, t2.t, t2.kpa)
    assert [e.kind for e in events] == [READY, SEALED, LOST, READY, SEALED]


def test_hysteresis_no_chatter_at_seal_threshold():
    # Learn -60, then sit exactly on the seal threshold (4 kPa below) for 20 s with noise.
    rng = np.random.default_rng(21)
    det = ContactDetector()
    det.start(0.0)
    t, v = noise_trace(1000.0, 2000, level_kpa=-60.0, seed=20)
    events = feed(det, t, v)
    assert [e.kind for e in events] == [READY]
    thr = known(det.baseline_kpa) - det.seal_threshold_kpa
    t2 = 2.0 + np.arange(20_000) / 1000.0
    events = feed(det, t2, thr + rng.normal(0.0, 0.3, t2.size))
    assert [e.kind for e in events] == [SEALED]  # once, then it stays sealed


def test_hysteresis_no_chatter_at_lost_threshold():
    tr = vacuum_trace(1000.0, end_t=5.0, seal_t=4.0, seed=22)
    det, events = run(tr)
    assert [e.kind for e in events] == [READY, SEALED]
    # Rise to just short of "back at the open level" and sit there, noisy, for 20 s: lost once
    # (rise criterion), the new level is learned, no re-seal.
    rng = np.random.default_rng(23)
    level = known(det.baseline_kpa) - 1.0
    t2 = 5.0 + np.arange(20_000) / 1000.0
    events = feed(det, t2, level + rng.normal(0.0, 0.3, t2.size))
    assert [e.kind for e in events] == [LOST, READY]
    assert det.baseline_kpa == pytest.approx(level, abs=0.2)


def test_hysteresis_no_chatter_between_thresholds():
    # Sealed shallowly, then hovering in the 2 kPa band between the seal and back-open levels.
    det = ContactDetector()
    det.start(0.0)
    t, v = noise_trace(1000.0, 2000, level_kpa=-60.0, seed=26)
    feed(det, t, v)
    base = known(det.baseline_kpa)
    rng = np.random.default_rng(27)
    t2 = 2.0 + np.arange(30_000) / 1000.0
    v2 = np.where(t2 < 3.0, base - 3.0, base - 1.5) + rng.normal(0.0, 0.3, t2.size)
    events = feed(det, t2, v2)
    assert [e.kind for e in events] == [SEALED]


def test_partial_rise_below_threshold_is_not_lost():
    tr = vacuum_trace(1000.0, end_t=5.0, seal_t=4.0, seed=24)
    det, _ = run(tr)
    level = known(det.sealed_level_kpa)
    t2 = 5.0 + np.arange(5000) / 1000.0
    events = feed(det, t2, level + 3.0 + np.random.default_rng(25).normal(0, 0.3, t2.size))
    assert events == []
    assert det.state is ContactState.SEALED


# ---- learning edge cases --------------------------------------------------------------------
def test_sealed_at_vacuum_on_is_reported():
    # Suckers already pressed on the surface: the line goes straight to the sealed level.
    tr = vacuum_trace(1000.0, end_t=4.0, vacuum_on_t=2.0, seal_t=2.05, lost_t=3.5, seed=30)
    det, events = run(tr)
    assert [e.kind for e in events] == [SEALED, LOST, READY]
    assert events[0].baseline_kpa is None
    assert "sealed during pull-down" in events[0].evidence
    assert events[0].t - known(tr.seal_t) < 0.2  # no waiting for the pull-down to settle
    # After the lost it learns the open level it never saw.
    assert events[2].t > 3.5 and det.baseline_kpa == pytest.approx(-60.0, abs=0.5)
    assert det.state is ContactState.OPEN


@pytest.mark.parametrize(
    "level,offset,noise,expect",
    [
        (-72.0, 1.0, 0.3, "sealed during pull-down"),
        (-85.0, -1.0, 0.3, "sealed during pull-down"),
        # Noisy line: not clearly below while falling, decided once the level settles.
        (-74.0, 0.0, 2.0, "sealed at vacuum-on"),
        (-65.0, -1.0, 0.3, None),
        (-50.0, 1.0, 0.3, None),
    ],
)
def test_direct_seal_splits_the_stated_ranges(level, offset, noise, expect):
    # Vacuum switched on with the suckers already on the surface (or not): extremes of the ranges.
    tr = vacuum_trace(
        1000.0, end_t=4.0, vacuum_on_t=1.0, seal_t=None, open_kpa=level, offset_kpa=offset,
        noise_kpa=noise, seed=32,
    )  # fmt: skip
    det, events = run(tr)
    assert [e.kind for e in events] == [SEALED if expect else READY]
    assert det.state is (ContactState.SEALED if expect else ContactState.OPEN)
    if expect:
        assert expect in events[0].evidence


def test_grip_straight_after_a_release_learns_the_open_level_not_the_turn():
    """Issue 17 item 2's real-node sequence, under load: the vacuum comes back on while the line
    is still venting from the last seal (or before the vent reached the board). The windows
    going up and coming down again averaged alike, the turn was taken as settled (at -49.6 kPa
    with 8 kPa of 'noise') and the seal 25 kPa deeper went unseen."""
    wrong = []
    t = np.arange(0.0, 2.5, 0.01)
    noise = np.random.default_rng(34).normal(0.0, 0.3, t.size)
    for vent_at in np.arange(0.0, 0.1, 0.02):
        for on_at in np.arange(vent_at + 0.02, 0.3, 0.02):
            seal_at = on_at + 1.2  # once the pull-down has settled: the open level is learned
            steps = [Step(vent_at, 0.0, 0.05), Step(on_at, -60.0, 0.3), Step(seal_at, -75.0, 0.012)]
            det = ContactDetector()
            det.start(0.0)
            events = feed(det, t, first_order_levels(t, steps, start_kpa=-75.0) + noise)
            learned = [e.level_kpa for e in events if e.kind is READY]  # none if sealed first
            if any(abs(x + 60.0) > 1.5 for x in learned) or events[-1].kind is not SEALED:
                wrong.append((round(vent_at, 2), round(on_at, 2), [e.evidence for e in events]))
    assert wrong == []


def test_direct_seal_can_be_switched_off():
    tr = vacuum_trace(1000.0, end_t=3.0, vacuum_on_t=1.0, seal_t=None, open_kpa=-80.0, seed=33)
    det, events = run(tr, ContactConfig(direct_seal=False))
    assert [e.kind for e in events] == [READY] and det.baseline_kpa == pytest.approx(-80, abs=1.0)


def test_no_vacuum_stays_learning():
    det = ContactDetector()
    det.start(0.0)
    t, v = noise_trace(100.0, 1000, level_kpa=-1.0, seed=31)
    assert feed(det, t, v) == []
    assert det.state is ContactState.LEARNING
    assert det.baseline_kpa is None


def test_unsettled_line_is_accepted_after_learn_timeout():
    det = ContactDetector()
    det.start(0.0)
    t = np.arange(0, 320) / 100.0
    v = -40.0 - 8.0 * t  # keeps falling at 8 kPa/s
    events = feed(det, t, v)
    assert [e.kind for e in events] == [READY]
    assert "NOT settled" in events[0].evidence
    assert events[0].t >= 3.0
