"""Contact detector on synthetic vacuum signals (seeded, deterministic, no sleeps): latency over
random scenes and the grip-after-release grid. The named cases (false alarms, lost, learning
edge cases) are the shared table, test/data/contact_cases.yaml (test_contact_table.py)."""

from __future__ import annotations

import numpy as np
from helpers import known
from synthetic_vacuum import Step, first_order_levels, vacuum_trace

from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEvent,
    ContactEventKind,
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


# ---- learning edge cases --------------------------------------------------------------------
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
