"""Task state machine: whole sequences and every failure exit (the plant is task_plant.py)."""

from __future__ import annotations

from dataclasses import replace
from itertools import pairwise

import pytest
from task_plant import (
    ARM_CFG,
    DT,
    TASK_ACTIVE,
    Plant,
    assert_made_safe,
    contact,
    drive_to,
    fault_of,
)

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactEvent, ContactEventKind
from octogripper_ros.task.events import (
    ACTIVE_PHASES,
    CallArm,
    DriverFault,
    Finished,
    Flow,
    LinkLost,
    Outcome,
    Phase,
    PhaseChanged,
    Reason,
    SetInflation,
    SetVacuum,
    TaskRequest,
)


# ---- whole sequences ------------------------------------------------------------------------
def test_sheet_task_timeline():
    # Seed timeline: vacuum at 2 s, seal at 4 s, wrap at 6.5 s, transport at 8 s, deliver at 12 s.
    p = Plant(t0=0.0, seal_at=2.0)
    p.run(2.0)
    d = p.request(TaskRequest.START_TASK)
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
    p.request(TaskRequest.START_TASK)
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
    d = p.request(TaskRequest.GRIP)
    assert d.accepted and d.reason is Reason.GRIP_REQUESTED
    p.run_until(Phase.HOLD)
    (fin,) = p.of(Finished)
    assert (fin.attempt_id, fin.outcome) == (d.attempt_id, Outcome.HELD)
    assert [ph for ph, _ in p.phase_times()] == [Phase.ATTACH, Phase.WRAP, Phase.HOLD]
    assert p.m.status().vacuum_on and p.m.status().inflation_setpoint_kpa == 250.0
    p.run(5.0)
    assert p.m.phase is Phase.HOLD  # holds indefinitely
    r = p.request(TaskRequest.RELEASE)
    assert r.accepted
    assert_made_safe(r.actions)
    p.run_until(Phase.IDLE)
    assert len(p.of(Finished)) == 1  # the grip attempt was answered once, at hold


def test_grip_without_wrap_never_inflates():
    p = Plant(TaskConfig(grip_wraps=False))
    p.request(TaskRequest.GRIP)
    p.run_until(Phase.HOLD)
    assert [ph for ph, _ in p.phase_times()] == [Phase.ATTACH, Phase.HOLD]
    assert all(a.kpa == 0.0 for a in p.of(SetInflation))


def test_wrap_time_only_when_pressure_not_required():
    p = Plant(TaskConfig(wrap_require_pressure=False), inflation_max=10.0)
    p.request(TaskRequest.GRIP)
    p.run_until(Phase.HOLD, limit=3.0)


def test_lost_while_settling_waits_for_next_seal():
    p = Plant(seal_at=None)
    p.request(TaskRequest.START_TASK)
    p.run(1.0)
    p.event(contact(ContactEventKind.SEALED, p.t))
    p.run(0.3)
    p.event(contact(ContactEventKind.LOST, p.t))
    p.run(1.0)
    assert p.m.phase is Phase.ATTACH
    p.event(contact(ContactEventKind.SEALED, p.t))
    p.run(0.5 + DT)
    assert p.m.phase is Phase.LIFT


# ---- failure exits --------------------------------------------------------------------------
def test_attach_timeout():
    p = Plant(seal_at=None)
    p.request(TaskRequest.START_TASK)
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
    p.request(TaskRequest.GRIP)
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
    r = p.request(TaskRequest.RELEASE)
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
    d = p.request(TaskRequest.ABORT)
    assert d.accepted and d.reason is Reason.ABORTED
    assert_made_safe(d.actions, vacuum_off=True)
    assert p.m.phase is Phase.IDLE
    fins = [a for a in d.actions if isinstance(a, Finished)]
    assert [f.outcome for f in fins] == ([Outcome.ABORTED] if open_attempt else [])
    p.run(1.0)
    assert p.m.phase is Phase.IDLE


def test_a_fault_in_idle_changes_nothing_and_says_nothing():
    p = Plant()
    # The node hears the driver's cause once and logs it itself: the machine adds no line.
    assert p.event(DriverFault("over-pressure")) == [] and p.event(LinkLost("cable")) == []
    assert p.m.phase is Phase.IDLE and not p.m.status().link_ok


def test_link_loss_in_fault_switches_held_vacuum_off():
    p = drive_to(Phase.LIFT, ARM_CFG, arm_ok=False, arm_delay=0.3)
    p.run(0.3 + DT)
    assert p.m.status().vacuum_on
    acts = p.event(LinkLost())
    assert SetVacuum(False) in acts and p.m.phase is Phase.FAULT
    assert "vacuum switched off" in acts[0].text  # what it did, said once
    assert p.m.status().reason is Reason.ARM_FAILED  # the first cause stays on record
