"""Detector + machine together (TaskCore) on a simulated line: the node's view of the core."""

from __future__ import annotations

import math

import numpy as np
import pytest

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactState
from octogripper_ros.task.core import TaskCore
from octogripper_ros.task.events import (
    Finished,
    LinkLost,
    Outcome,
    Phase,
    PhaseChanged,
    Reason,
    SetInflation,
    SetVacuum,
    TaskRequest,
    Vent,
)


class Line:
    """Vacuum and inflation lines with first-order dynamics and sensor noise."""

    def __init__(self, rate_hz: float, contact_t: float | None, slip_t: float | None, seed: int):
        self.dt = 1.0 / rate_hz
        self.contact_t, self.slip_t = contact_t, slip_t
        self.rng = np.random.default_rng(seed)
        self.vac = self.infl = 0.0
        self.vac_on = False
        self.infl_sp = 0.0

    def apply(self, actions) -> None:
        for a in actions:
            if isinstance(a, SetVacuum):
                self.vac_on = a.on
            elif isinstance(a, SetInflation):
                self.infl_sp = a.kpa
            elif isinstance(a, Vent):
                self.infl_sp = 0.0

    def sample(self, t: float) -> tuple[float, float]:
        attached = (
            self.vac_on
            and self.contact_t is not None
            and t >= self.contact_t
            and (self.slip_t is None or t < self.slip_t)
        )
        target, tau = (-80.0, 0.008) if attached else ((-60.0, 0.3) if self.vac_on else (0.0, 0.05))
        if self.vac_on and not attached and self.vac < -62.0:
            tau = 0.008  # detaching is fast too
        self.vac += (target - self.vac) * (1 - math.exp(-self.dt / tau))
        self.infl += (self.infl_sp - self.infl) * (1 - math.exp(-self.dt / 0.1))
        return self.infl + self.rng.normal(0, 0.5), self.vac + self.rng.normal(0, 0.3)


def simulate(rate_hz=1000.0, contact_t=4.0, slip_t=None, end_t=14.0, start_t=2.0, seed=0, **cfg):
    core = TaskCore(TaskConfig(**cfg), now=0.0)
    line = Line(rate_hz, contact_t, slip_t, seed)
    record = []
    n = round(end_t * rate_hz)
    for i in range(n):
        t = i / rate_hz
        if abs(t - start_t) < 0.5 / rate_hz:
            d = core.request(TaskRequest.START_TASK, t)
            assert d.accepted
            record += [(t, a) for a in d.actions]
            line.apply(d.actions)
        infl, vac = line.sample(t)
        acts = core.on_pressures(t, infl, vac)
        if i % max(1, round(rate_hz / 50)) == 0:
            acts += core.tick(t)
        line.apply(acts)
        record += [(t, a) for a in acts]
    return core, record


def phase_times(record):
    return [(a.phase, t, a.reason) for t, a in record if isinstance(a, PhaseChanged)]


@pytest.mark.parametrize("rate_hz", [100.0, 1000.0])
def test_sheet_task_end_to_end(rate_hz):
    core, record = simulate(rate_hz)
    phases = phase_times(record)
    assert [p for p, _, _ in phases] == [
        Phase.ATTACH, Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.RELEASE,
        Phase.IDLE,
    ]  # fmt: skip
    lift_t = phases[1][1]
    # seal at 4 s + detection latency + 0.5 s settle
    assert 4.5 < lift_t < 4.5 + (0.03 if rate_hz == 100.0 else 0.015)
    assert core.last_contact is not None and core.last_contact.kind.value == "sealed"
    fins = [a for _, a in record if isinstance(a, Finished)]
    assert [f.outcome for f in fins] == [Outcome.DELIVERED]
    assert core.detector.state is ContactState.OFF  # vacuum off after delivery


def test_slip_in_transport_fails_fast_and_safe():
    core, record = simulate(1000.0, slip_t=9.0)
    phases = phase_times(record)
    fault = [(t, r) for p, t, r in phases if p is Phase.FAULT]
    assert len(fault) == 1
    t_fault, reason = fault[0]
    assert reason is Reason.OBJECT_LOST and 9.0 < t_fault < 9.03
    after = [a for t, a in record if t == t_fault]
    assert SetVacuum(False) in after and Vent() in after
    assert core.machine.phase is Phase.FAULT
    assert core.detector.state is ContactState.OFF


def test_no_object_times_out_with_reason():
    core, record = simulate(100.0, contact_t=None, end_t=13.0)
    fins = [a for _, a in record if isinstance(a, Finished)]
    assert [(f.outcome, f.reason) for f in fins] == [(Outcome.FAILED, Reason.ATTACH_TIMEOUT)]
    assert "no seal" in fins[0].text
    assert core.machine.status().reason is Reason.ATTACH_TIMEOUT


def test_link_lost_through_core():
    core, _ = simulate(100.0, end_t=5.0)
    acts = core.on_event(LinkLost(), 5.0)
    assert SetVacuum(False) in acts and core.detector.state is ContactState.OFF
    assert core.machine.phase is Phase.FAULT
