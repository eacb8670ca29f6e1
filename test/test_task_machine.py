"""Task state machine: whole sequences, every failure exit, refusals, and a property test.

A small plant stands in for the node + board: it executes the machine's actions (vacuum,
inflation with a first-order response, arm calls answered after a delay) and feeds readings,
contact events and ticks back, all on an injected clock (no sleeps).
"""

from __future__ import annotations

import math
from dataclasses import replace
from itertools import pairwise

import pytest

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactEvent, ContactEventKind
from octogripper_ros.task.events import (
    ACTIVE_PHASES,
    ArmResult,
    CallArm,
    DriverFault,
    Finished,
    Flow,
    LinkLost,
    LinkRestored,
    Outcome,
    Phase,
    PhaseChanged,
    Pressures,
    Reason,
    Request,
    SetInflation,
    SetVacuum,
    Vent,
)
from octogripper_ros.task.machine import TaskMachine

DT = 0.01
ARM_CFG = TaskConfig(
    lift_service="arm/lift", transport_service="arm/transport", deliver_service="arm/place"
)


def contact(kind: ContactEventKind, t: float) -> ContactEvent:
    return ContactEvent(kind, t, t - 0.005, -60.0, -80.0, -20.0, 3, f"test {kind.value}")


class Plant:
    """Executes actions and produces the machine's inputs."""

    def __init__(
        self,
        config: TaskConfig | None = None,
        *,
        seal_at: float | None = 0.5,  # after vacuum-on
        arm_delay: float = 1.0,
        arm_ok: bool = True,
        arm_answers: bool = True,
        arm_motions: tuple[str, ...] = (
            "lift",
            "transport",
            "deliver",
        ),  # where arm_ok/answers apply
        vent_works: bool = True,
        inflation_tau: float = 0.1,
        inflation_max: float = 1000.0,  # a regulator that cannot reach the target
        t0: float = 0.0,
    ) -> None:
        self.m = TaskMachine(config, now=t0)
        self.cfg = self.m.config
        self.t = t0
        self.seal_at, self.arm_delay, self.arm_ok = seal_at, arm_delay, arm_ok
        self.arm_answers, self.inflation_tau, self.inflation_max = (
            arm_answers, inflation_tau, inflation_max,
        )  # fmt: skip
        self.arm_motions, self.vent_works = arm_motions, vent_works
        self.record: list[tuple[float, object]] = []
        self.vac_on = False
        self.vac_on_at: float | None = None
        self.sealed = False
        self.inflation = 0.0
        self.inflation_sp = 0.0
        self.arm_calls: list[tuple[float, CallArm]] = []

    # -- plumbing -----------------------------------------------------------------------
    def apply(self, actions) -> list:
        for a in actions:
            self.record.append((self.t, a))
            if isinstance(a, SetVacuum):
                if a.on and not self.vac_on:
                    self.vac_on_at, self.sealed = self.t, False
                self.vac_on = a.on
            elif isinstance(a, SetInflation) and (a.kpa > 0 or self.vent_works):
                self.inflation_sp = a.kpa
            elif isinstance(a, Vent) and self.vent_works:
                self.inflation_sp = 0.0
            elif isinstance(a, CallArm):
                self.arm_calls.append((self.t + self.arm_delay, a))
        return actions

    def request(self, req: Request):
        d = self.m.request(req, self.t)
        self.apply(d.actions)
        return d

    def event(self, ev) -> list:
        return self.apply(self.m.handle(ev, self.t))

    def step(self) -> None:
        self.t = round(self.t + DT, 9)
        target = min(self.inflation_sp, self.inflation_max)
        self.inflation += (target - self.inflation) * (1 - math.exp(-DT / self.inflation_tau))
        vac = 0.0 if self.vent_works else -60.0
        if self.vac_on:
            vac = -80.0 if self.sealed else -60.0
            due = self.seal_at is not None and self.t - self.vac_on_at >= self.seal_at
            if due and not self.sealed:
                self.sealed = True
                self.event(contact(ContactEventKind.SEALED, self.t))
        for due, call in list(self.arm_calls):
            if self.t >= due:
                self.arm_calls.remove((due, call))
                faulty = call.motion in self.arm_motions
                if self.arm_answers or not faulty:
                    ok = self.arm_ok or not faulty
                    self.event(ArmResult(call.call_id, ok, "arm says so"))
        self.event(Pressures(self.inflation, vac))
        self.apply(self.m.tick(self.t))

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / DT)):
            self.step()

    def run_until(self, phase: Phase, limit: float = 60.0) -> None:
        end = self.t + limit
        while self.m.phase is not phase:
            assert self.t < end, f"never reached {phase}; stuck in {self.m.phase}"
            self.step()

    # -- views --------------------------------------------------------------------------
    def of(self, kind) -> list:
        return [a for _, a in self.record if isinstance(a, kind)]

    def phase_times(self) -> list[tuple[Phase, float]]:
        return [(a.phase, t) for t, a in self.record if isinstance(a, PhaseChanged)]


def assert_made_safe(actions, vacuum_off: bool = True) -> None:
    assert SetInflation(0.0) in actions and Vent() in actions
    assert (SetVacuum(False) in actions) is vacuum_off


# ---- whole sequences ------------------------------------------------------------------------
def test_sheet_task_timeline():
    # Seed timeline: vacuum at 2 s, seal at 4 s, wrap at 6.5 s, transport at 8 s, deliver at 12 s.
    p = Plant(t0=0.0, seal_at=2.0)
    p.run(2.0)
    d = p.request(Request.START_TASK)
    assert d.accepted and d.attempt_id == 1 and SetVacuum(True) in d.actions
    p.run_until(Phase.IDLE, limit=15.0)
    times = dict(p.phase_times())
    assert [ph for ph, _ in p.phase_times()] == [
        Phase.ATTACH, Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.RELEASE,
        Phase.IDLE,
    ]  # fmt: skip
    assert times[Phase.ATTACH] == pytest.approx(2.0)
    assert times[Phase.LIFT] == pytest.approx(4.5)
    assert times[Phase.WRAP] == pytest.approx(6.5)
    assert times[Phase.TRANSPORT] == pytest.approx(8.0)
    assert times[Phase.DELIVER] == pytest.approx(12.0)
    assert times[Phase.RELEASE] == pytest.approx(12.0)
    assert 12.0 < times[Phase.IDLE] < 13.0  # as soon as both lines read near ambient
    assert p.of(SetInflation)[0] == SetInflation(250.0)
    (fin,) = p.of(Finished)
    assert (fin.attempt_id, fin.flow, fin.outcome, fin.success) == (
        1,
        Flow.TASK,
        Outcome.DELIVERED,
        True,
    )
    assert p.of(SetVacuum)[-1] == SetVacuum(False) and p.inflation < 5.0


def test_task_with_arm_services():
    p = Plant(ARM_CFG, arm_delay=0.7)
    p.request(Request.START_TASK)
    p.run_until(Phase.IDLE)
    calls = p.of(CallArm)
    assert [(c.motion, c.service) for c in calls] == [
        ("lift", "arm/lift"), ("transport", "arm/transport"), ("deliver", "arm/place"),
    ]  # fmt: skip
    assert len({c.call_id for c in calls}) == 3
    times = p.phase_times()
    dur = {ph: t1 - t0 for (ph, t0), (_, t1) in pairwise(times)}
    for ph in (Phase.LIFT, Phase.TRANSPORT, Phase.DELIVER):
        assert dur[ph] == pytest.approx(0.7, abs=DT + 1e-9)  # the arm's time, not lift_s
    assert [r for _, a in p.record if isinstance(a, PhaseChanged) for r in [a.reason]].count(
        Reason.ARM_DONE
    ) == 3
    assert p.of(Finished)[-1].outcome is Outcome.DELIVERED


def test_grip_hold_release():
    p = Plant()
    d = p.request(Request.GRIP)
    assert d.accepted and d.reason is Reason.GRIP_REQUESTED
    p.run_until(Phase.HOLD)
    (fin,) = p.of(Finished)
    assert (fin.attempt_id, fin.outcome) == (d.attempt_id, Outcome.HELD)
    assert [ph for ph, _ in p.phase_times()] == [Phase.ATTACH, Phase.WRAP, Phase.HOLD]
    assert p.m.status().vacuum_on and p.m.status().inflation_setpoint_kpa == 250.0
    p.run(5.0)
    assert p.m.phase is Phase.HOLD  # holds indefinitely
    r = p.request(Request.RELEASE)
    assert r.accepted
    assert_made_safe(r.actions)
    p.run_until(Phase.IDLE)
    assert len(p.of(Finished)) == 1  # the grip attempt was answered once, at hold


def test_grip_without_wrap_never_inflates():
    p = Plant(TaskConfig(grip_wraps=False))
    p.request(Request.GRIP)
    p.run_until(Phase.HOLD)
    assert [ph for ph, _ in p.phase_times()] == [Phase.ATTACH, Phase.HOLD]
    assert all(a.kpa == 0.0 for a in p.of(SetInflation))


def test_wrap_time_only_when_pressure_not_required():
    p = Plant(TaskConfig(wrap_require_pressure=False), inflation_max=10.0)
    p.request(Request.GRIP)
    p.run_until(Phase.HOLD, limit=3.0)


def test_lost_while_settling_waits_for_next_seal():
    p = Plant(seal_at=None)
    p.request(Request.START_TASK)
    p.run(1.0)
    p.event(contact(ContactEventKind.SEALED, p.t))
    p.run(0.3)
    p.event(contact(ContactEventKind.LOST, p.t))
    p.run(1.0)
    assert p.m.phase is Phase.ATTACH
    p.event(contact(ContactEventKind.SEALED, p.t))
    p.run(0.5 + DT)
    assert p.m.phase is Phase.LIFT


# ---- positioning helper for failure tests -------------------------------------------------
def drive_to(phase: Phase, config: TaskConfig | None = None, **plant) -> Plant:
    cfg = config or TaskConfig()
    if phase is Phase.DELIVER and not cfg.deliver_service:
        cfg = replace(cfg, deliver_s=1.0)  # a deliver phase that lasts
    if phase is Phase.RELEASE:
        cfg = replace(cfg, release_s=2.0)
        plant.setdefault("vent_works", False)  # never reads ambient: release lasts release_s
    p = Plant(cfg, **plant)
    p.request(Request.GRIP if phase is Phase.HOLD else Request.START_TASK)
    if phase is not Phase.ATTACH:
        p.run_until(phase)
    p.record.clear()
    return p


TASK_ACTIVE = [Phase.ATTACH, Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.RELEASE]


def fault_of(p: Plant, actions) -> PhaseChanged:
    changes = [a for a in actions if isinstance(a, PhaseChanged)]
    assert changes and changes[-1].phase is Phase.FAULT, changes
    assert p.m.phase is Phase.FAULT
    return changes[-1]


# ---- failure exits --------------------------------------------------------------------------
def test_attach_timeout():
    p = Plant(seal_at=None)
    p.request(Request.START_TASK)
    p.run(9.9)
    assert p.m.phase is Phase.ATTACH
    p.run(0.2)
    assert p.m.phase is Phase.FAULT
    acts = [a for _, a in p.record]
    assert_made_safe(acts)
    fin = p.of(Finished)[-1]
    assert (fin.outcome, fin.reason) == (Outcome.FAILED, Reason.ATTACH_TIMEOUT)
    assert "never settled" in fin.text
    assert p.m.status().reason is Reason.ATTACH_TIMEOUT


def test_attach_timeout_text_after_ready():
    p = Plant(seal_at=None)
    p.request(Request.GRIP)
    p.event(ContactEvent(ContactEventKind.READY, p.t, p.t, -60, -60, 0, 10, "learned"))
    p.run(10.1)
    assert "no seal" in p.of(Finished)[-1].text


@pytest.mark.parametrize(
    "phase", [Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.HOLD]
)
def test_object_lost(phase):
    p = drive_to(phase)
    acts = p.event(contact(ContactEventKind.LOST, p.t))
    change = fault_of(p, acts)
    assert change.reason is Reason.OBJECT_LOST and change.previous is phase
    assert_made_safe(acts, vacuum_off=True)


@pytest.mark.parametrize("phase", [*TASK_ACTIVE, Phase.HOLD])
@pytest.mark.parametrize("make", [DriverFault, LinkLost])
def test_driver_fault_and_link_lost(phase, make):
    p = drive_to(phase)
    acts = p.event(make("boom"))
    change = fault_of(p, acts)
    assert change.reason is (Reason.DRIVER_FAULT if make is DriverFault else Reason.LINK_LOST)
    assert_made_safe(acts, vacuum_off=True)


@pytest.mark.parametrize("phase", [Phase.LIFT, Phase.TRANSPORT, Phase.DELIVER])
def test_arm_failure_keeps_object(phase):
    p = drive_to(phase, ARM_CFG, arm_ok=False, arm_delay=0.3, arm_motions=(phase.value,))
    p.run(0.3 + DT)
    acts = [a for _, a in p.record]
    change = fault_of(p, acts)
    assert change.reason is Reason.ARM_FAILED and change.previous is phase
    assert_made_safe(acts, vacuum_off=False)  # default: hold the object, vent inflation
    assert p.m.status().vacuum_on and "vacuum kept on" in change.text
    # The user lets go explicitly.
    r = p.request(Request.RELEASE)
    assert r.accepted and SetVacuum(False) in r.actions
    p.run_until(Phase.IDLE)


@pytest.mark.parametrize("phase", [Phase.LIFT, Phase.TRANSPORT, Phase.DELIVER])
def test_arm_timeout(phase):
    p = drive_to(phase, ARM_CFG, arm_answers=False, arm_motions=(phase.value,))
    p.run(29.9)
    assert p.m.phase is phase
    p.run(0.2)
    change = fault_of(p, [a for _, a in p.record])
    assert change.reason is Reason.ARM_TIMEOUT


def test_arm_failure_can_switch_vacuum_off():
    p = drive_to(Phase.LIFT, replace(ARM_CFG, hold_vacuum_on=()), arm_ok=False, arm_delay=0.3)
    p.run(0.3 + DT)
    assert_made_safe([a for _, a in p.record], vacuum_off=True)


def test_wrap_timeout():
    p = drive_to(Phase.WRAP, inflation_max=200.0)  # regulator tops out below 95 % of 250
    p.run(2.9)
    assert p.m.phase is Phase.WRAP
    p.run(0.2)
    change = fault_of(p, [a for _, a in p.record])
    assert change.reason is Reason.WRAP_TIMEOUT and "last: 200" in change.text
    assert_made_safe([a for _, a in p.record], vacuum_off=False)


@pytest.mark.parametrize("phase", [*TASK_ACTIVE, Phase.HOLD, Phase.FAULT, Phase.IDLE])
def test_abort_in_every_phase(phase):
    if phase is Phase.FAULT:
        p = drive_to(Phase.LIFT)
        p.event(DriverFault())
    elif phase is Phase.IDLE:
        p = Plant()
    else:
        p = drive_to(phase)
    open_attempt = phase in ACTIVE_PHASES and phase is not Phase.HOLD
    d = p.request(Request.ABORT)
    assert d.accepted and d.reason is Reason.ABORTED
    assert_made_safe(d.actions, vacuum_off=True)
    assert p.m.phase is Phase.IDLE
    fins = [a for a in d.actions if isinstance(a, Finished)]
    assert [f.outcome for f in fins] == ([Outcome.ABORTED] if open_attempt else [])
    p.run(1.0)
    assert p.m.phase is Phase.IDLE


def test_fault_in_idle_is_logged_only():
    p = Plant()
    acts = p.event(DriverFault("over-pressure"))
    assert p.m.phase is Phase.IDLE and not any(isinstance(a, PhaseChanged) for a in acts)


def test_link_loss_in_fault_switches_held_vacuum_off():
    p = drive_to(Phase.LIFT, ARM_CFG, arm_ok=False, arm_delay=0.3)
    p.run(0.3 + DT)
    assert p.m.status().vacuum_on
    acts = p.event(LinkLost())
    assert SetVacuum(False) in acts and p.m.phase is Phase.FAULT
    assert p.m.status().reason is Reason.ARM_FAILED  # the first cause stays on record


# ---- requests -------------------------------------------------------------------------------
ALL_PHASES = [*TASK_ACTIVE, Phase.HOLD, Phase.FAULT, Phase.IDLE]


def plant_in(phase: Phase) -> Plant:
    if phase is Phase.FAULT:
        p = drive_to(Phase.LIFT)
        p.event(DriverFault())
        return p
    return Plant() if phase is Phase.IDLE else drive_to(phase)


@pytest.mark.parametrize("phase", ALL_PHASES)
@pytest.mark.parametrize("req", [Request.GRIP, Request.START_TASK, Request.RELEASE])
def test_refused_requests_change_nothing(phase, req):
    p = plant_in(phase)
    accepted_in = {
        Request.GRIP: {Phase.IDLE, Phase.FAULT},
        Request.START_TASK: {Phase.IDLE, Phase.FAULT},
        Request.RELEASE: {Phase.HOLD, Phase.FAULT},
    }[req]
    before = p.m.status()
    can = p.m.can(req)
    d = p.request(req)
    assert d.accepted is (phase in accepted_in) is can
    if not d.accepted:
        assert d.actions == [] and p.m.status() == before and d.attempt_id is None
        assert d.reason in (Reason.BUSY, Reason.NOTHING_TO_RELEASE) and phase.value in d.text


def test_start_refused_while_link_down_and_accepted_after_restore():
    p = Plant()
    p.event(LinkLost())
    assert not p.m.can(Request.GRIP)
    d = p.request(Request.GRIP)
    assert not d.accepted and d.reason is Reason.LINK_DOWN and d.actions == []
    p.event(LinkRestored())
    assert p.request(Request.GRIP).accepted


def test_new_attempt_from_fault_and_stale_arm_result_ignored():
    p = drive_to(Phase.LIFT, ARM_CFG, arm_answers=False)
    (_, old_call) = p.arm_calls[-1]  # issued on entering lift, never answered
    p.request(Request.ABORT)
    d = p.request(Request.START_TASK)
    assert d.attempt_id == 2
    p.run_until(Phase.LIFT)
    acts = p.event(ArmResult(old_call.call_id, True, "late"))
    assert p.m.phase is Phase.LIFT and not any(isinstance(a, PhaseChanged) for a in acts)


def test_clock_jumping_back_does_not_rewind_timers():
    p = Plant(seal_at=None)
    p.request(Request.GRIP)
    p.run(9.0)
    p.m.tick(1.0)  # sim time reset: clamped
    acts = p.m.tick(p.t + 1.1)
    assert any(isinstance(a, PhaseChanged) and a.reason is Reason.ATTACH_TIMEOUT for a in acts)
    assert p.m.tick(math.nan) == []


def test_unknown_event_is_a_programming_error():
    with pytest.raises(TypeError):
        TaskMachine().handle("sealed", 0.0)  # type: ignore[arg-type]


def test_release_needs_a_reading_after_the_vent():
    m = TaskMachine(TaskConfig(deliver_s=0.0, release_s=1.0))
    m.request(Request.START_TASK, 0.0)
    m.handle(contact(ContactEventKind.SEALED, 0.1), 0.1)
    m.tick(0.6)  # lift
    m.tick(2.6)  # wrap
    m.handle(Pressures(250.0, -80.0), 3.0)
    m.tick(4.1)  # transport (4.1 - 2.6 is a hair under 1.5 in floating point), ends at 8.1
    assert m.phase is Phase.TRANSPORT
    # A reading at the very instant transport ends (vacuum still -80, but say it read 0) must
    # not count as "vented": it was taken before the vent command.
    m.handle(Pressures(0.0, 0.0), 8.1)
    assert m.phase is Phase.RELEASE
    m.handle(Pressures(1.0, -1.0), 8.2)
    assert m.phase is Phase.IDLE and m.status().reason is Reason.VENTED
