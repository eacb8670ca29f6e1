"""GripperGoals (the action's ROS-free logic) and EffortModel, on the task core and a plant."""

from __future__ import annotations

import itertools
import math

import pytest

from octogripper_ros.model.geometry import Design
from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactConfig
from octogripper_ros.task.core import TaskCore
from octogripper_ros.task.effort import EffortModel
from octogripper_ros.task.events import (
    ArmResult,
    Decision,
    DriverFault,
    Finished,
    LinkLost,
    LinkRestored,
    Phase,
    Reason,
    Request,
    SetInflation,
    SetVacuum,
    Vent,
)
from octogripper_ros.task.gripper_goal import GoalEnd, GoalSettings, GoalStatus, GripperGoals

DT = 0.01
EFFORT = EffortModel(Design(alpha_deg=4.5))


class Plant:
    """Task core + first-order lines + the node's routing, stepped in simulated time."""

    def __init__(
        self,
        seal_after_s: float | None = 0.5,
        settings: GoalSettings | None = None,
        slip_after_s: float | None = None,
        wrap_s: float = 0.3,
    ) -> None:
        config = TaskConfig(
            seal_settle_s=0.1, wrap_s=wrap_s, wrap_timeout_s=wrap_s + 3.0,
            attach_timeout_s=3.0, release_s=0.5,
        )  # fmt: skip
        self.slip_after_s = slip_after_s  # from vacuum-on: the object lets go
        self.t = 0.0
        self.core = TaskCore(config, ContactConfig(), self.t)
        self.seal_after_s = seal_after_s
        self.vacuum_on_at: float | None = None
        self.vac = self.infl = self.infl_sp = 0.0
        self.commands: list[object] = []
        self.ends: list[GoalEnd] = []
        self.goals = GripperGoals(self.core, settings or GoalSettings(), EFFORT, self.submit)

    def submit(self, request: Request, wrap_kpa: float | None) -> Decision:
        decision = self.core.request(request, self.t, wrap_kpa)
        self.apply(decision.actions)
        return decision

    def apply(self, actions: list) -> None:
        for a in actions:
            if isinstance(a, SetVacuum):
                self.vacuum_on_at = self.t if a.on else None
            elif isinstance(a, SetInflation):
                self.infl_sp = a.kpa
            elif isinstance(a, Vent):
                self.infl_sp = 0.0
            elif isinstance(a, Finished):
                self.ends += self.goals.on_finished(a)
            if isinstance(a, SetVacuum | SetInflation | Vent):
                self.commands.append(a)

    def start(self, goal: str, position: float, max_effort: float = 0.0) -> None:
        self.ends += self.goals.start(goal, position, max_effort, self.t)

    def event(self, event: ArmResult | DriverFault | LinkLost | LinkRestored) -> None:
        self.apply(self.core.on_event(event, self.t))

    def run(self, seconds: float, until: str | None = None) -> None:
        """Step the lines; stop early once goal `until` has ended."""
        for _ in range(round(seconds / DT)):
            self.t += DT
            since = None if self.vacuum_on_at is None else self.t - self.vacuum_on_at
            on = since is not None
            sealed = (
                since is not None and self.seal_after_s is not None and since >= self.seal_after_s
            )
            slipped = (
                since is not None and self.slip_after_s is not None and since >= self.slip_after_s
            )
            target = -80.0 if sealed and not slipped else (-60.0 if on else 0.0)
            self.vac += (target - self.vac) * (1 - math.exp(-DT / 0.05))
            self.infl += (self.infl_sp - self.infl) * (1 - math.exp(-DT / 0.05))
            self.apply(self.core.on_pressures(self.t, self.infl, self.vac))
            self.apply(self.core.tick(self.t))
            self.ends += self.goals.poll(self.t)
            if until and self.ended(until):
                return

    def ended(self, goal: str) -> GoalEnd | None:
        return next((e for e in self.ends if e.goal_id == goal), None)

    def end_of(self, goal: str) -> GoalEnd:
        """How `goal` ended (the test fails here if it has not)."""
        end = self.ended(goal)
        assert end is not None, f"goal {goal} has not ended"
        return end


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
    p.submit(Request.START_TASK, None)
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
    p.ends += p.goals.cancel("a")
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
    p.submit(Request.ABORT, None)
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
            p.core.request(Request.GRIP, p.t, bad)
    assert p.core.machine.phase is Phase.IDLE  # refused before anything changed
