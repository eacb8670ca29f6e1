"""GripperGoals (the action's ROS-free logic) and EffortModel, on the task core and a plant."""

from __future__ import annotations

import itertools
import math

import pytest
from goal_plant import DT, EFFORT, Plant

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.events import (
    DriverFault,
    LinkLost,
    Phase,
    Reason,
    SetInflation,
    SetVacuum,
    TaskRequest,
    Vent,
)
from octogripper_ros.task.gripper_goal import GoalKind, GoalSettings, GoalStatus


def test_check_rejects_bad_numbers_and_grips_during_the_task_sequence() -> None:
    p = Plant()
    assert p.goals.check(1.0, 0.0) == "" and p.goals.check(0.0, 2.5) == ""
    for position, effort, word in [
        (math.nan, 0.0, "position"),
        (-math.inf, 0.0, "position"),
        (1.0, math.inf, "max_effort"),
        (1.0, -0.1, ">= 0"),
    ]:
        assert word in p.goals.check(position, effort)
    assert p.core.machine.phase is Phase.IDLE and not p.commands  # checking changes nothing
    p.submit(TaskRequest.START_TASK, None)
    assert "start_task" in p.goals.check(1.0, 0.0)
    assert p.goals.check(0.0, 0.0) == ""  # letting go is always allowed
    assert p.goals.kind_of(0.5) == "release" and p.goals.kind_of(0.51) == "grip"


def test_grip_holds_then_release_vents() -> None:
    p = Plant()
    p.start("a", 1.0)
    assert p.goals.state() == p.goals.state() and not p.goals.state().reached_goal
    p.run(5.0, until="a")
    end = p.end_of("a")
    assert end.status is GoalStatus.SUCCEEDED and end.state.reached_goal and end.state.stalled
    assert end.state.position == pytest.approx(1.0, abs=0.06)
    assert end.state.effort == pytest.approx(EFFORT.force_n(250.0), rel=0.05)
    p.start("b", 0.0)
    p.run(3.0, until="b")
    end = p.end_of("b")
    assert end.status is GoalStatus.SUCCEEDED and end.state.reached_goal
    assert not end.state.stalled and end.state.position < 0.05
    assert p.core.machine.phase is Phase.IDLE


def test_max_effort_lowers_the_wrap_setpoint() -> None:
    p = Plant()
    p.start("a", 1.0, max_effort=1.0)
    p.run(5.0, until="a")
    wraps = [c.kpa for c in p.commands if isinstance(c, SetInflation) and c.kpa > 0]
    assert wraps == [pytest.approx(EFFORT.capped_wrap_kpa(1.0, 250.0))]
    assert wraps[0] < 240.0
    assert p.end_of("a").state.effort <= 1.0 * 1.05


@pytest.mark.parametrize("phase", [Phase.ATTACH, Phase.WRAP])
def test_cancel_makes_safe_and_ends_canceled(phase: Phase) -> None:
    p = Plant(seal_after_s=0.5 if phase is Phase.WRAP else None)
    p.start("a", 1.0)
    for _ in range(300):
        p.run(DT)
        if p.core.machine.phase is phase:
            break
    assert p.core.machine.phase is phase
    p.commands.clear()
    p.cancel("a")
    (end,) = p.ends
    assert end.status is GoalStatus.CANCELED and not end.state.reached_goal
    assert SetInflation(0.0) in p.commands and Vent() in p.commands
    assert SetVacuum(False) in p.commands
    assert p.core.machine.phase is Phase.IDLE
    assert p.goals.cancel("a") == []  # an ended goal cannot be canceled again


def test_a_newer_grip_preempts_and_joins_the_running_attempt() -> None:
    p = Plant(seal_after_s=1.0)
    p.start("a", 1.0)
    p.run(0.3)
    p.commands.clear()
    p.start("b", 1.0)
    (preempted,) = p.ends
    assert preempted.goal_id == "a" and preempted.status is GoalStatus.ABORTED
    assert preempted.reason == "preempted"
    assert not p.commands  # nothing vented, nothing restarted
    p.run(5.0, until="b")
    assert p.end_of("b").status is GoalStatus.SUCCEEDED
    p.start("c", 1.0)  # while holding: at once
    assert p.end_of("c").status is GoalStatus.SUCCEEDED and p.end_of("c").state.stalled


def test_a_release_goal_preempts_a_grip_and_lets_go() -> None:
    p = Plant(seal_after_s=None)
    p.start("a", 1.0)
    p.run(0.3)
    p.start("b", 0.0)
    assert p.end_of("a").status is GoalStatus.ABORTED
    assert p.core.machine.phase is Phase.IDLE and SetVacuum(False) in p.commands
    p.run(3.0, until="b")
    assert p.end_of("b").status is GoalStatus.SUCCEEDED


@pytest.mark.parametrize(
    ("event", "reason"),
    [(LinkLost("cable pulled"), Reason.LINK_LOST), (DriverFault("overpressure"), "driver_fault")],
)
def test_a_failure_mid_goal_aborts_it_with_the_reason(
    event: LinkLost | DriverFault, reason: str
) -> None:
    p = Plant(seal_after_s=None)
    p.start("a", 1.0)
    p.run(0.3)
    p.event(event)
    end = p.end_of("a")
    assert end.status is GoalStatus.ABORTED and end.reason == reason
    assert not end.state.reached_goal and p.core.machine.phase is Phase.FAULT


def test_an_object_lost_mid_wrap_aborts_the_goal() -> None:
    p = Plant(seal_after_s=0.3, slip_after_s=1.0, wrap_s=2.0)
    p.start("a", 1.0)
    p.run(3.0, until="a")
    end = p.end_of("a")
    assert end.status is GoalStatus.ABORTED and end.reason == "object_lost"
    assert "wrap" in end.text and p.infl_sp == 0.0


def test_no_contact_aborts_with_attach_timeout() -> None:
    p = Plant(seal_after_s=None)
    p.start("a", 1.0)
    p.run(5.0, until="a")
    end = p.end_of("a")
    assert end.status is GoalStatus.ABORTED and end.reason == "attach_timeout"
    assert "no contact" in end.text


def test_the_abort_service_during_a_goal_aborts_it() -> None:
    p = Plant(seal_after_s=None)
    p.start("a", 1.0)
    p.run(0.2)
    p.submit(TaskRequest.ABORT, None)
    assert p.end_of("a").status is GoalStatus.ABORTED
    assert p.end_of("a").reason == "aborted"


def test_grip_timeout_aborts_the_attempt() -> None:
    p = Plant(seal_after_s=None, settings=GoalSettings(grip_timeout_s=0.5))
    p.start("a", 1.0)
    p.run(2.0, until="a")
    end = p.end_of("a")
    assert end.status is GoalStatus.ABORTED and end.reason == "grip_timeout"
    assert p.core.machine.phase is Phase.IDLE and p.infl_sp == 0.0


def test_a_release_that_does_not_vent_aborts_after_its_timeout() -> None:
    p = Plant(settings=GoalSettings(release_timeout_s=0.5))
    p.start("a", 1.0)
    p.run(5.0, until="a")
    p.start("b", 0.0)
    p.infl_sp = 200.0  # a regulator stuck open: the line never comes down
    p.commands.clear()
    p.run(0.1)
    p.infl_sp = 200.0
    p.run(1.0, until="b")
    end = p.end_of("b")
    assert end.status is GoalStatus.ABORTED and end.reason == "release_timeout"
    assert "inflation" in end.text


def test_effort_model_caps_invert_its_force() -> None:
    forces = EFFORT.forces_n
    assert all(b >= a for a, b in itertools.pairwise(forces))
    assert EFFORT.force_n(0.0) == 0.0 < EFFORT.force_n(250.0)
    for cap in (0.05, 0.5, 1.0, 1.4):
        kpa = EFFORT.capped_wrap_kpa(cap, 250.0)
        assert kpa < 250.0 and EFFORT.force_n(kpa) == pytest.approx(cap, rel=1e-6)
    assert EFFORT.capped_wrap_kpa(0.0, 250.0) == 250.0  # 0 = no limit
    assert EFFORT.capped_wrap_kpa(100.0, 250.0) == 250.0  # a cap that does not bind
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="max_effort"):
            EFFORT.capped_wrap_kpa(bad, 250.0)


def test_the_machine_takes_a_lower_wrap_never_a_higher_one() -> None:
    p = Plant()
    for bad in (0.0, -5.0, 250.1, math.nan):
        with pytest.raises(ValueError, match="wrap_kpa"):
            p.core.request(TaskRequest.GRIP, p.t, bad)
    assert p.core.machine.phase is Phase.IDLE  # refused before anything changed


def test_a_grip_goal_after_a_failed_task_is_a_fresh_attempt_not_busy() -> None:
    p = Plant(seal_after_s=None)
    p.submit(TaskRequest.START_TASK, None)
    p.run(5.0)  # no object: attach_timeout, the task's flow stays on record in fault
    assert p.core.machine.phase is Phase.FAULT
    assert p.goals.check(1.0, 0.0) == ""  # not "busy: the start_task sequence is in fault"
    p.seal_after_s = 0.3
    p.start("a", 1.0)
    p.run(p.goals.bound_s(GoalKind.GRIP), until="a")
    assert p.end_of("a").status is GoalStatus.SUCCEEDED


def test_a_release_goal_overtaken_by_the_grip_service_ends_at_once() -> None:
    p = Plant(seal_after_s=None)
    p.start("r", 0.0)  # idle: waits for ambient readings
    p.submit(TaskRequest.GRIP, None)  # another client, through the service
    p.run(DT)
    end = p.end_of("r")
    assert (end.status, end.reason) == (GoalStatus.ABORTED, "preempted")
    assert "grip attempt 1" in end.text and p.core.machine.phase is Phase.ATTACH


def test_a_grip_that_ends_inside_its_own_request_ends_its_goal() -> None:
    # An attach timeout so short that it is due at the request itself.
    config = TaskConfig(attach_timeout_s=1e-12, seal_settle_s=0.1, wrap_s=0.3)
    p = Plant(seal_after_s=None, config=config)
    p.start("a", 1.0)
    end = p.end_of("a")
    assert (end.status, end.reason) == (GoalStatus.ABORTED, "attach_timeout")


def test_a_grip_goal_s_bound_is_the_sum_of_its_phases_timeouts() -> None:
    p = Plant()
    cfg = p.core.machine.config
    assert p.goals.bound_s(GoalKind.GRIP) == pytest.approx(
        cfg.attach_timeout_s + cfg.seal_settle_s + cfg.wrap_timeout_s
    )
    assert p.goals.bound_s(GoalKind.RELEASE) == p.goals.settings.release_timeout_s
    short = Plant(settings=GoalSettings(grip_timeout_s=1.0))
    assert short.goals.bound_s(GoalKind.GRIP) == 1.0


def test_a_release_with_no_readings_says_so_not_the_stale_ones() -> None:
    p = Plant(settings=GoalSettings(release_timeout_s=0.5))
    p.start("a", 1.0)
    p.run(5.0, until="a")  # held at 250 kPa
    p.start("b", 0.0)
    p.run(1.0, until="b", readings=False)  # the driver stopped publishing (deactivated)
    end = p.end_of("b")
    assert (end.status, end.reason) == (GoalStatus.ABORTED, "release_timeout")
    assert end.text == "no pressure readings within 0.5 s to confirm the lines vented"
