"""Task state machine: requests refused or accepted, and a property test over random events."""

from __future__ import annotations

import math

import pytest
from task_plant import (
    ALL_PHASES,
    ARM_CFG,
    Plant,
    contact,
    drive_to,
    plant_in,
)

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactEventKind
from octogripper_ros.task.events import (
    ArmResult,
    LinkLost,
    LinkRestored,
    Phase,
    PhaseChanged,
    Pressures,
    Reason,
    SetVacuum,
    TaskRequest,
)
from octogripper_ros.task.machine import TaskMachine


@pytest.mark.parametrize("phase", ALL_PHASES)
@pytest.mark.parametrize("req", [TaskRequest.GRIP, TaskRequest.START_TASK, TaskRequest.RELEASE])
def test_refused_requests_change_nothing(phase, req):
    p = plant_in(phase)
    accepted_in = {
        TaskRequest.GRIP: {Phase.IDLE, Phase.FAULT},
        TaskRequest.START_TASK: {Phase.IDLE, Phase.FAULT},
        TaskRequest.RELEASE: {Phase.HOLD, Phase.FAULT},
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
    assert not p.m.can(TaskRequest.GRIP)
    d = p.request(TaskRequest.GRIP)
    assert not d.accepted and d.reason is Reason.LINK_DOWN and d.actions == []
    assert d.text == "grip refused: link to the board lost"
    p.event(LinkLost("driver is connected but not active"))
    assert p.request(TaskRequest.GRIP).text == "grip refused: driver is connected but not active"
    p.event(LinkRestored())
    assert p.request(TaskRequest.GRIP).accepted


def test_new_attempt_from_fault_and_stale_arm_result_ignored():
    p = drive_to(Phase.LIFT, ARM_CFG, arm_answers=False)
    (_, old_call) = p.arm_calls[-1]  # issued on entering lift, never answered
    p.request(TaskRequest.ABORT)
    d = p.request(TaskRequest.START_TASK)
    assert d.attempt_id == 2
    p.run_until(Phase.LIFT)
    acts = p.event(ArmResult(old_call.call_id, True, "late"))
    assert p.m.phase is Phase.LIFT and not any(isinstance(a, PhaseChanged) for a in acts)


def test_clock_jumping_back_does_not_rewind_timers():
    p = Plant(seal_at=None)
    p.request(TaskRequest.GRIP)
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
    m.request(TaskRequest.START_TASK, 0.0)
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


@pytest.mark.parametrize("req", [TaskRequest.GRIP, TaskRequest.START_TASK])
def test_a_new_attempt_cuts_letting_go_short_with_a_fresh_attach(req):
    p = drive_to(Phase.HOLD)
    p.request(TaskRequest.RELEASE)
    assert p.m.phase is Phase.RELEASE and not p.m.status().attempt_open
    again = p.request(TaskRequest.RELEASE)
    assert not again.accepted and "already releasing" in again.text
    d = p.request(req)
    assert d.accepted and d.attempt_id == 2 and p.m.phase is Phase.ATTACH
    assert d.actions[0] == SetVacuum(True)  # the vent was done on entering release
    p.run_until(Phase.HOLD if req is TaskRequest.GRIP else Phase.IDLE)


def test_the_task_s_own_release_is_not_cut_short():
    p = drive_to(Phase.RELEASE)  # the end of start_task: its attempt is still open
    assert p.m.status().attempt_open
    for req in (TaskRequest.GRIP, TaskRequest.START_TASK):
        d = p.request(req)
        assert not d.accepted and d.reason is Reason.BUSY and p.m.phase is Phase.RELEASE
