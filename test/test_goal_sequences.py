"""Goal sequences in any order and timing: grip/release goals from two clients, cancels, the
grip/release/start_task/abort services, storms, link and driver trouble, an object that comes
and goes. Every goal ends, once, with a status and a reason, within its bound; every attempt
the machine starts finishes within the sum of its phases' timeouts (Hypothesis stateful)."""

from __future__ import annotations

from goal_plant import DT, Plant
from hypothesis import settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, precondition, rule
from hypothesis_profiles import examples

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.events import (
    DriverFault,
    Flow,
    LinkLost,
    LinkRestored,
    Phase,
    SetVacuum,
    TaskRequest,
)
from octogripper_ros.task.gripper_goal import GoalKind, GoalSettings, GoalStatus

CONFIG = TaskConfig(
    attach_timeout_s=2.0, seal_settle_s=0.1, lift_s=0.3, wrap_s=0.3, wrap_timeout_s=1.0,
    transport_s=0.5, deliver_s=0.0, release_s=0.5,
)  # fmt: skip
SETTINGS = GoalSettings(release_timeout_s=1.5)
# One tick of slack: the plant, like the node, notices a timeout at the step after it is due.
SLACK = 2 * DT + 1e-9


def attempt_bound(flow: Flow) -> float:
    """The sum of an attempt's phases' timeouts (the arm motions are timed here)."""
    c = CONFIG
    attach = c.attach_timeout_s + c.seal_settle_s
    if flow is Flow.GRIP:
        return attach + (c.wrap_timeout_s if c.grip_wraps else 0.0)
    return attach + c.lift_s + c.wrap_timeout_s + c.transport_s + c.deliver_s + c.release_s


class GoalSequences(RuleBasedStateMachine):
    def __init__(self) -> None:
        super().__init__()
        self.p = Plant(seal_after_s=0.3, settings=SETTINGS, config=CONFIG)
        self.goals: dict[str, tuple[float, float]] = {}  # accepted goal -> (start, bound)
        self.by_client: dict[str, list[str]] = {"A": [], "B": []}
        self.attempts: dict[int, tuple[float, Flow]] = {}  # attempt -> (start, flow)

    # -- what users do --------------------------------------------------------------------
    def _send(self, client: str, position: float, max_effort: float) -> None:
        goals = self.p.goals
        if goals.check(position, max_effort):
            return  # rejected at goal time: never accepted, nothing to end
        goal = f"{client}{len(self.goals)}"
        self.goals[goal] = (self.p.t, goals.bound_s(goals.kind_of(position)))
        self.by_client[client].append(goal)
        self.p.start(goal, position, max_effort)
        self._note_attempt()

    @rule(client=st.sampled_from("AB"), grip=st.booleans(), effort=st.sampled_from([0.0, 1.0]))
    def send_goal(self, client: str, grip: bool, effort: float) -> None:
        self._send(client, 1.0 if grip else 0.0, effort)

    @rule(
        grips=st.lists(st.booleans(), min_size=10, max_size=100),
        apart=st.sampled_from([0.0, DT]),
    )
    def storm(self, grips: list[bool], apart: float) -> None:
        """Up to 100 goals within a second, both clients, back to back or a step apart."""
        for i, grip in enumerate(grips):
            self._send("AB"[i % 2], 1.0 if grip else 0.0, 0.0)
            if apart:
                self.wait(apart)

    @rule(client=st.sampled_from("AB"), latest=st.booleans())
    def cancel(self, client: str, latest: bool) -> None:
        mine = self.by_client[client]
        if mine:
            self.p.cancel(mine[-1] if latest else mine[0])

    @rule(request=st.sampled_from(list(TaskRequest)))
    def service(self, request: TaskRequest) -> None:
        self.p.submit(request, None)
        self._note_attempt()

    @rule(seconds=st.sampled_from([DT, 0.05, 0.2, 0.5, 1.0, 2.5]))
    def wait(self, seconds: float) -> None:
        self.p.run(seconds)

    @rule(present=st.booleans())
    def object_there(self, present: bool) -> None:
        self.p.seal_after_s = 0.3 if present else None

    @rule(event=st.sampled_from(["link_lost", "link_restored", "driver_fault"]))
    def trouble(self, event: str) -> None:
        make = {"link_lost": LinkLost, "link_restored": LinkRestored, "driver_fault": DriverFault}
        self.p.event(make[event]())

    @precondition(
        lambda self: (
            self.p.core.machine.phase is Phase.HOLD and self.p.core.machine.status().link_ok
        )
    )
    @rule(client=st.sampled_from("AB"))
    def release_then_grip_at_once(self, client: str) -> None:
        """The sequence of issue 17 item 2: from hold, a release goal and at once a grip."""
        self._send(client, 0.0, 0.0)
        self._send(client, 1.0, 0.0)
        assert self.p.core.machine.phase is Phase.ATTACH  # a fresh attach, not the release's
        assert self.p.commands[-1] == SetVacuum(True)

    def _note_attempt(self) -> None:
        status = self.p.core.machine.status()
        if status.attempt_id and status.attempt_id not in self.attempts:
            assert status.flow is not None
            self.attempts[status.attempt_id] = (status.since, status.flow)

    # -- what must hold -------------------------------------------------------------------
    @invariant()
    def every_goal_ends_in_time_with_a_status_and_a_reason(self) -> None:
        p = self.p
        for goal, (start, bound) in self.goals.items():
            ended = p.end_times.get(goal)
            if ended is None:
                assert p.t - start <= bound + SLACK, f"goal {goal} still running at {p.t:.2f}"
                continue
            assert ended - start <= bound + SLACK, f"goal {goal}: {ended - start:.2f} s"
            end = p.end_of(goal)
            assert end.status in set(GoalStatus) and end.reason and end.text
        assert p.goals.active_id is None or p.goals.active_id not in p.end_times

    @invariant()
    def every_attempt_finishes_in_time(self) -> None:
        finished = {f.attempt_id: t for t, f in self.p.finished}
        for attempt, (start, flow) in self.attempts.items():
            end = finished.get(attempt, self.p.t)
            assert end - start <= attempt_bound(flow) + SLACK, f"attempt {attempt} ({flow})"

    @invariant()
    def a_resting_gripper_is_vented(self) -> None:
        status = self.p.core.machine.status()
        if status.phase in (Phase.IDLE, Phase.FAULT, Phase.RELEASE):
            assert status.inflation_setpoint_kpa == 0.0

    def teardown(self) -> None:
        # Long enough for anything still running to end by its own timeout.
        self.p.run(attempt_bound(Flow.TASK) + 0.5)
        self.every_goal_ends_in_time_with_a_status_and_a_reason()
        assert set(self.goals) <= set(self.p.end_times)
        self.every_attempt_finishes_in_time()
        assert set(self.attempts) <= {f.attempt_id for _, f in self.p.finished}


GoalSequences.TestCase.settings = settings(
    max_examples=examples(150), stateful_step_count=25, deadline=None
)
test_goal_sequences = GoalSequences.TestCase


def test_release_then_grip_at_once_runs_a_fresh_attach_and_holds() -> None:
    p = Plant(seal_after_s=0.3, settings=SETTINGS, config=CONFIG)
    p.start("grip", 1.0)
    p.run(3.0, until="grip")
    assert p.end_of("grip").status is GoalStatus.SUCCEEDED
    p.start("release", 0.0)
    p.start("again", 1.0)
    assert p.end_of("release").status is GoalStatus.ABORTED  # preempted
    assert p.end_of("release").reason == "preempted"
    status = p.core.machine.status()
    assert status.phase is Phase.ATTACH and status.attempt_id == 2 and status.vacuum_on
    p.run(p.goals.bound_s(GoalKind.GRIP), until="again")
    assert p.end_of("again").status is GoalStatus.SUCCEEDED
    assert p.end_times["again"] - p.end_times["release"] < 1.5  # held again, not 30 s of nothing
