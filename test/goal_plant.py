"""GripperGoals on the task core and first-order lines, stepped in simulated time: the node's
routing (every Finished to the goals, a poll each step) without ROS, for the goal tests."""

from __future__ import annotations

import math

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
    SetInflation,
    SetVacuum,
    TaskRequest,
    Vent,
)
from octogripper_ros.task.gripper_goal import GoalEnd, GoalSettings, GripperGoals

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
        config: TaskConfig | None = None,
    ) -> None:
        config = config or TaskConfig(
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
        self.end_times: dict[str, float] = {}  # goal -> when it ended
        self.finished: list[tuple[float, Finished]] = []  # every attempt's end, when
        self.goals = GripperGoals(self.core, settings or GoalSettings(), EFFORT, self.submit)

    def submit(self, request: TaskRequest, wrap_kpa: float | None) -> Decision:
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
                self.finished.append((self.t, a))
                self._ended(self.goals.on_finished(a))
            if isinstance(a, SetVacuum | SetInflation | Vent):
                self.commands.append(a)

    def start(self, goal: str, position: float, max_effort: float = 0.0) -> None:
        self._ended(self.goals.start(goal, position, max_effort, self.t))

    def cancel(self, goal: str) -> None:
        self._ended(self.goals.cancel(goal))

    def event(self, event: ArmResult | DriverFault | LinkLost | LinkRestored) -> None:
        self.apply(self.core.on_event(event, self.t))

    def run(self, seconds: float, until: str | None = None, readings: bool = True) -> None:
        """Step the lines; stop early once goal `until` has ended. `readings=False`: the
        driver publishes nothing (deactivated, cable pulled)."""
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
            if readings:
                self.apply(self.core.on_pressures(self.t, self.infl, self.vac))
            self.apply(self.core.tick(self.t))
            self._ended(self.goals.poll(self.t))
            if until and self.ended(until):
                return

    def _ended(self, ends: list[GoalEnd]) -> None:
        for end in ends:
            assert end.goal_id not in self.end_times, f"goal {end.goal_id} ended twice"
            self.end_times[end.goal_id] = self.t
        self.ends += ends

    def ended(self, goal: str) -> GoalEnd | None:
        return next((e for e in self.ends if e.goal_id == goal), None)

    def end_of(self, goal: str) -> GoalEnd:
        """How `goal` ended (the test fails here if it has not)."""
        end = self.ended(goal)
        assert end is not None, f"goal {goal} has not ended"
        return end
