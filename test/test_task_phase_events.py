"""Every phase x every input the task machine can receive: where it goes, and that it stays
safe and quiet. The table is the contract (docs/TASK_CORE.md); a change to it fails here."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from task_plant import ARM_CFG, DT, Plant, contact, drive_to

from octogripper_ros.task.contact import ContactEventKind
from octogripper_ros.task.events import (
    ACTIVE_PHASES,
    ArmResult,
    CallArm,
    DriverFault,
    Finished,
    LinkLost,
    LinkRestored,
    Phase,
    PhaseChanged,
    Pressures,
    SetInflation,
    SetVacuum,
    TaskRequest,
    Vent,
)

ARM_PHASES = (Phase.LIFT, Phase.TRANSPORT, Phase.DELIVER)


def in_phase(where: str) -> Plant:
    """A plant whose machine sits in `where` (a phase, or 'letting_go': release after hold)."""
    if where == "letting_go":
        p = drive_to(Phase.HOLD)
        p.request(TaskRequest.RELEASE)
        return p
    phase = Phase(where)
    if phase is Phase.IDLE:
        return Plant()
    if phase is Phase.FAULT:
        p = drive_to(Phase.ATTACH)
        p.event(DriverFault())
        return p
    if phase in ARM_PHASES:  # an arm service that has not answered yet
        return drive_to(phase, ARM_CFG, arm_answers=False, arm_motions=(phase.value,))
    return drive_to(phase)


WHERE = [p.value for p in Phase] + ["letting_go"]


def arm_call(p: Plant) -> int:
    calls = [a for _, a in p.record if isinstance(a, CallArm)] + [c for _, c in p.arm_calls]
    return calls[-1].call_id if calls else 0


Input = Callable[[Plant], list]
INPUTS: dict[str, Input] = {
    "link_lost": lambda p: p.event(LinkLost("cable")),
    "driver_fault": lambda p: p.event(DriverFault("overpressure")),
    "link_restored": lambda p: p.event(LinkRestored()),
    "ready": lambda p: p.event(contact(ContactEventKind.READY, p.t)),
    "sealed": lambda p: p.event(contact(ContactEventKind.SEALED, p.t)),
    "lost": lambda p: p.event(contact(ContactEventKind.LOST, p.t)),
    "wrap_pressure": lambda p: p.event(Pressures(250.0, -80.0)),
    "ambient": lambda p: p.event(Pressures(0.0, 0.0)),
    "arm_done": lambda p: p.event(ArmResult(arm_call(p), True, "ok")),
    "arm_failed": lambda p: p.event(ArmResult(arm_call(p), False, "joint limit")),
    "arm_stale": lambda p: p.event(ArmResult(arm_call(p) + 99, True, "late")),
    "much_later": lambda p: p.apply(p.m.tick(p.t + 100.0)),
}


def requesting(request: TaskRequest) -> Input:
    return lambda p: p.request(request).actions


INPUTS |= {f"request_{r.value}": requesting(r) for r in TaskRequest}


def expected(where: str, name: str) -> Phase:
    """Where the machine must be after input `name` in `where`."""
    phase = Phase.RELEASE if where == "letting_go" else Phase(where)
    letting_go = where == "letting_go"
    if name in ("link_lost", "driver_fault"):
        return Phase.FAULT if phase in ACTIVE_PHASES else phase
    if name == "lost":
        failing = {Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.HOLD}
        return Phase.FAULT if phase in failing else phase
    if name == "ambient":  # a reading after the vent: the release is over
        return Phase.IDLE if phase is Phase.RELEASE else phase
    if name in ("arm_done", "arm_failed") and phase in ARM_PHASES:
        after = {
            Phase.LIFT: Phase.WRAP,
            Phase.TRANSPORT: Phase.DELIVER,
            Phase.DELIVER: Phase.RELEASE,
        }
        return after[phase] if name == "arm_done" else Phase.FAULT
    if name == "much_later":  # nothing waits for ever but hold
        return {Phase.RELEASE: Phase.IDLE, Phase.HOLD: Phase.HOLD}.get(
            phase, Phase.FAULT if phase in ACTIVE_PHASES else phase
        )
    if name in ("request_grip", "request_start_task"):
        fresh = phase in (Phase.IDLE, Phase.FAULT) or letting_go
        return Phase.ATTACH if fresh else phase
    if name == "request_release":
        return Phase.RELEASE if phase in (Phase.HOLD, Phase.FAULT) else phase
    if name == "request_abort":
        return Phase.IDLE
    return phase  # link_restored, ready, sealed (attach settles first), arm_stale, wrap_pressure


@pytest.mark.parametrize("name", list(INPUTS))
@pytest.mark.parametrize("where", WHERE)
def test_every_phase_takes_every_input(where: str, name: str) -> None:
    p = in_phase(where)
    p.t = round(p.t + DT, 9)  # readings from now on are newer than the last phase change
    before = p.m.status()
    attempt_was_open = before.attempt_open
    actions = INPUTS[name](p)
    status = p.m.status()
    assert status.phase is expected(where, name), (where, name, actions)
    changes = [a for a in actions if isinstance(a, PhaseChanged)]
    if status.phase is Phase.FAULT and before.phase is not Phase.FAULT:
        assert SetInflation(0.0) in actions and Vent() in actions  # a failure vents at once
        assert changes[-1].reason.value and changes[-1].text
    if status.phase in (Phase.IDLE, Phase.FAULT, Phase.RELEASE):
        assert status.inflation_setpoint_kpa == 0.0
    if status.phase is Phase.ATTACH and before.phase is not Phase.ATTACH:
        assert SetVacuum(True) in actions
        assert status.attempt_id == before.attempt_id + 1 and status.attempt_open
    finished = [a for a in actions if isinstance(a, Finished)]
    assert len(finished) <= 1 + (status.attempt_id != before.attempt_id)
    if finished and status.attempt_id == before.attempt_id:
        assert attempt_was_open and not status.attempt_open  # the open attempt, answered once
    resting = before.phase in (Phase.IDLE, Phase.FAULT)
    if resting and not before.vacuum_on and name in ("link_lost", "driver_fault", "link_restored"):
        assert actions == []  # quiet: the node logs the driver's cause, nothing to do here
    if not changes:
        assert status.phase is before.phase
