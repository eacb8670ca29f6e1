"""control_msgs/GripperCommand goals on the task machine: the action's logic, without ROS.

    goals = GripperGoals(core, settings, effort, submit)
    why = goals.check(position, max_effort)     # goal time: '' = accept, else the reason
    ends = goals.start(goal_id, position, max_effort, now)
    ends = goals.cancel(goal_id)
    ends = goals.on_finished(finished)          # every Finished the core emits
    ends = goals.poll(now)                      # a timer (feedback rate): release and timeouts
    state = goals.state()                       # feedback / result fields for the active goal

`submit(request, wrap_kpa)` is the node's one way into the core, the same the grip, release,
start_task and abort services use; `GoalEnd`s tell the node which goal ends and how. Times are
steady-clock seconds.

Meaning for this gripper (the action's fields were made for jaws):
- goal `command.position` > `grip_threshold`: grip (vacuum on, attach on the contact signal,
  wrap as the profile says, hold). Otherwise: release (vacuum off, inflation vented).
- goal `command.max_effort` (N): caps the wrap pressure through the model's force (effort.py);
  0 = no limit. The vacuum is never capped.
- `position`: fraction of the wrap reached, measured inflation / the profile's wrap pressure,
  0 (open) .. 1 (fully curled); a vacuum-only grip holds at 0.
- `effort`: the model's force (N) at the measured inflation.
- `stalled`: the arm holds an object (attached, wrapped, not moving: phase hold).
- `reached_goal`: grip: held; release: both lines read within `ambient_tol_kpa` of ambient.

One goal is active at a time. A newer goal preempts it, as ros2_control's gripper action
controller does (MoveIt's simple controller manager is built against it): the older goal ends
aborted ("preempted") and the newer one takes over. A grip goal during a grip attempt that has
not finished yet (from a goal or the grip service) joins that attempt: nothing is vented or
restarted. A grip goal while holding succeeds at once; anywhere else (idle, fault, letting go
after a release) it starts a fresh attempt, attach first. A release goal always acts: from hold
or fault through the machine's release, from any working phase through abort. Cancel does what
`abort` does (inflation vented, vacuum off: an attached object is let go) and ends the goal
canceled. A release goal that a new attempt overtakes (the grip service, start_task) ends
aborted ("preempted") at once rather than waiting out its timeout.

Every goal ends, with a status and a reason, within its bound (`bound_s`): a grip within the
machine's attach, settle and wrap timeouts (or `grip_timeout_s`, if shorter), a release within
`release_timeout_s`, a preempted or canceled goal at once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

from octogripper_ros.description import wrap_fraction
from octogripper_ros.settings import check, check_finite
from octogripper_ros.task.core import TaskCore
from octogripper_ros.task.effort import EffortModel
from octogripper_ros.task.events import (
    ACTIVE_PHASES,
    Decision,
    Finished,
    Flow,
    Outcome,
    Phase,
    TaskRequest,
)

Submit = Callable[[TaskRequest, float | None], Decision]


class GoalKind(StrEnum):
    GRIP = "grip"
    RELEASE = "release"


class GoalStatus(StrEnum):
    SUCCEEDED = "succeeded"
    ABORTED = "aborted"
    CANCELED = "canceled"


@dataclass(frozen=True)
class GoalSettings:
    grip_threshold: float = 0.5  # command.position above this grips; at or below, releases
    grip_timeout_s: float = 30.0  # a grip attempt with no outcome by then is aborted
    release_timeout_s: float = 5.0  # lines not back near ambient by then: the release aborts

    def __post_init__(self) -> None:
        check_finite(self)
        for name in ("grip_timeout_s", "release_timeout_s"):
            check(getattr(self, name) > 0, f"GoalSettings.{name}", "must be > 0")


@dataclass(frozen=True)
class GripperState:
    """The four fields control_msgs' feedback and result share."""

    position: float
    effort: float
    stalled: bool
    reached_goal: bool


@dataclass(frozen=True)
class GoalEnd:
    goal_id: str
    status: GoalStatus
    reason: str  # a task Reason code, or "preempted" / "release_timeout" / "grip_timeout"
    text: str
    state: GripperState


@dataclass
class _Goal:
    goal_id: str
    kind: GoalKind
    started: float
    # grip: the machine attempt it follows; release: the last one when it began (a newer
    # attempt, from a service call, overtakes the release)
    attempt_id: int | None = None
    samples_at_start: tuple[int, int] = (0, 0)  # release: readings must be newer than this
    # Set when this object stops the goal itself (cancel, timeout) before it aborts the
    # machine: how the goal ends once the abort's Finished (or nothing, for a release) comes.
    stopping: tuple[GoalStatus, str, str] | None = None


class GripperGoals:
    def __init__(
        self, core: TaskCore, settings: GoalSettings, effort: EffortModel, submit: Submit
    ) -> None:
        self.core, self.settings, self.effort, self._submit = core, settings, effort, submit
        self._active: _Goal | None = None

    @property
    def active_id(self) -> str | None:
        return self._active.goal_id if self._active else None

    # -- goal time ------------------------------------------------------------------------
    def kind_of(self, position: float) -> GoalKind:
        return GoalKind.GRIP if position > self.settings.grip_threshold else GoalKind.RELEASE

    def check(self, position: float, max_effort: float) -> str:
        """Why a goal must be rejected ('' if it can be accepted); nothing changes."""
        if not math.isfinite(position):
            return f"command.position must be finite (got {position!r})"
        if not math.isfinite(max_effort):
            return f"command.max_effort must be finite (got {max_effort!r})"
        if max_effort < 0:
            return f"command.max_effort must be >= 0 N, 0 = no limit (got {max_effort!r})"
        status = self.core.machine.status()
        task_runs = status.flow is Flow.TASK and status.attempt_open
        if self.kind_of(position) is GoalKind.GRIP and task_runs:
            return f"busy: the start_task sequence is in {status.phase} (abort it first)"
        return ""

    def bound_s(self, kind: GoalKind) -> float:
        """The longest a goal of `kind` can run before it ends (ticks aside): a grip's attempt
        fails by the machine's own phase timeouts, a release by `release_timeout_s`."""
        if kind is GoalKind.RELEASE:
            return self.settings.release_timeout_s
        cfg = self.core.machine.config
        attempt = cfg.attach_timeout_s + cfg.seal_settle_s
        attempt += cfg.wrap_timeout_s if cfg.grip_wraps else 0.0
        return min(attempt, self.settings.grip_timeout_s)

    def start(self, goal_id: str, position: float, max_effort: float, now: float) -> list[GoalEnd]:
        """Take over as the active goal (preempting the previous one) and act on it."""
        ends = []
        if self._active is not None:
            ends.append(self._end(GoalStatus.ABORTED, "preempted", f"preempted by goal {goal_id}"))
        kind = self.kind_of(position)
        goal = _Goal(goal_id, kind, now)
        self._active = goal
        status = self.core.machine.status()
        if kind is GoalKind.GRIP:
            if status.phase is Phase.HOLD:
                return [*ends, self._end(GoalStatus.SUCCEEDED, "held", "already holding")]
            if status.flow is Flow.GRIP and status.attempt_open:
                goal.attempt_id = status.attempt_id  # join the running attempt
                return ends
            wrap = self.effort.capped_wrap_kpa(max_effort, self.core.machine.config.wrap_kpa)
            decision = self._submit(TaskRequest.GRIP, wrap)
            if not decision.accepted:
                return [*ends, self._end(GoalStatus.ABORTED, decision.reason, decision.text)]
            goal.attempt_id = decision.attempt_id
            # An attempt can end inside its own request (a timeout already due): its Finished
            # went by before this goal knew the attempt's id.
            last = self.core.machine.last_finished
            if last is not None and last.attempt_id == goal.attempt_id:
                return [*ends, *self.on_finished(last)]
            return ends
        goal.samples_at_start = self.core.sample_counts
        goal.attempt_id = self.core.machine.status().attempt_id  # a newer one overtakes it
        if status.phase in (Phase.HOLD, Phase.FAULT):
            request = TaskRequest.RELEASE
        elif status.phase in ACTIVE_PHASES and status.phase is not Phase.RELEASE:
            request = TaskRequest.ABORT  # let go now, from whatever was going on
        else:
            return ends  # idle or releasing already: wait for ambient
        decision = self._submit(request, None)
        if not decision.accepted:  # abort is never refused; release only outside hold/fault
            return [*ends, self._end(GoalStatus.ABORTED, decision.reason, decision.text)]
        return ends

    # -- while active ---------------------------------------------------------------------
    def cancel(self, goal_id: str) -> list[GoalEnd]:
        """Cancel: the abort service's safe state now, then the goal ends canceled."""
        goal = self._active
        if goal is None or goal.goal_id != goal_id:
            return []
        return self._stop(goal, GoalStatus.CANCELED, "canceled", "canceled: gripper vented")

    def on_finished(self, finished: Finished) -> list[GoalEnd]:
        goal = self._active
        if goal is None or goal.kind is not GoalKind.GRIP or goal.attempt_id != finished.attempt_id:
            return []
        if finished.outcome is Outcome.HELD:
            return [self._end(GoalStatus.SUCCEEDED, finished.reason, finished.text)]
        if finished.outcome is Outcome.ABORTED and goal.stopping is not None:
            return [self._end(*goal.stopping)]
        return [self._end(GoalStatus.ABORTED, finished.reason, finished.text)]

    def poll(self, now: float) -> list[GoalEnd]:
        goal = self._active
        if goal is None:
            return []
        elapsed = now - goal.started
        if goal.kind is GoalKind.GRIP:
            if elapsed < self.settings.grip_timeout_s:
                return []
            text = f"no outcome within grip_timeout_s {self.settings.grip_timeout_s:g} s: aborted"
            return self._stop(goal, GoalStatus.ABORTED, "grip_timeout", text)
        status = self.core.machine.status()
        if status.attempt_id != goal.attempt_id:
            text = f"preempted by {status.flow} attempt {status.attempt_id} (a service call)"
            return [self._end(GoalStatus.ABORTED, "preempted", text)]
        if self._vented(goal):
            return [self._end(GoalStatus.SUCCEEDED, "vented", "both lines near ambient")]
        if elapsed >= self.settings.release_timeout_s:
            r, within = self.core.readings, f"within {self.settings.release_timeout_s:g} s"
            text = (
                f"lines not near ambient {within} "
                f"(inflation {_kpa(r.inflation_kpa)}, vacuum {_kpa(r.vacuum_kpa)})"
            )
            if not self._fresh(goal):  # the last readings are from before: say what is true
                text = f"no pressure readings {within} to confirm the lines vented"
            return [self._end(GoalStatus.ABORTED, "release_timeout", text)]
        return []

    def state(self) -> GripperState:
        """Feedback for the active goal (or the gripper's state when none is)."""
        goal = self._active
        phase = self.core.machine.phase
        held = phase is Phase.HOLD
        releasing = goal is not None and goal.kind is GoalKind.RELEASE
        reached = self._vented(goal) if releasing and goal else held
        return self._state(stalled=held, reached=reached)

    # -- helpers --------------------------------------------------------------------------
    def _stop(self, goal: _Goal, status: GoalStatus, reason: str, text: str) -> list[GoalEnd]:
        """Abort the machine for this goal; a grip attempt's Finished ends it (on_finished,
        re-entered from submit), anything else ends here."""
        goal.stopping = (status, reason, text)
        self._submit(TaskRequest.ABORT, None)
        return [self._end(status, reason, text)] if self._active is goal else []

    def _vented(self, goal: _Goal) -> bool:
        if self.core.machine.phase in ACTIVE_PHASES:
            return False
        r, tol = self.core.readings, self.core.machine.config.ambient_tol_kpa
        lines = (r.inflation_kpa, r.vacuum_kpa)
        return self._fresh(goal) and all(v is not None and abs(v) <= tol for v in lines)

    def _fresh(self, goal: _Goal) -> bool:
        """Both lines have been read since the goal began."""
        counts = zip(self.core.sample_counts, goal.samples_at_start, strict=True)
        return all(n > n0 for n, n0 in counts)

    def _state(self, stalled: bool, reached: bool) -> GripperState:
        inflation = self.core.readings.inflation_kpa
        wrap = self.core.machine.config.wrap_kpa
        position = wrap_fraction(inflation, wrap)  # what joint_states' octogripper_joint says
        return GripperState(position, self.effort.force_n(inflation), stalled, reached)

    def _end(self, status: GoalStatus, reason: str, text: str) -> GoalEnd:
        assert self._active is not None
        goal, self._active = self._active, None
        succeeded = status is GoalStatus.SUCCEEDED
        held = self.core.machine.phase is Phase.HOLD
        state = self._state(stalled=held and succeeded, reached=succeeded)
        return GoalEnd(goal.goal_id, status, str(reason), text, state)


def _kpa(value: float | None) -> str:
    return "no reading" if value is None else f"{value:.1f} kPa"
