"""control_msgs/GripperCommand on the simulated stack, a client playing MoveIt (real rclpy)."""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path

import pytest
from action_client import STATUS
from control_msgs.action import GripperCommand
from diagnostic_msgs.msg import DiagnosticArray
from helpers import wait_until
from ros_helpers import hardware_of, sim_boards
from task_graph import Graph, assert_safe, fast_profile, graph, scene_file

from octogripper_ros.hardware_types import Line
from octogripper_ros.model.geometry import Design
from octogripper_ros.task.effort import EffortModel

pytestmark = pytest.mark.ros


class ActionDiagnostics:
    """The action's /diagnostics status, as a monitoring tool sees it."""

    def __init__(self, g: Graph) -> None:
        self.lock = threading.Lock()
        self.values: dict[str, str] = {}
        g.user.create_subscription(DiagnosticArray, "/diagnostics", self._on_array, 10)

    def _on_array(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name.endswith(": gripper_cmd"):
                with self.lock:
                    self.values = {kv.key: kv.value for kv in status.values}

    def get(self, key: str) -> str:
        with self.lock:
            return self.values.get(key, "")


def vacuum_off(g: Graph) -> None:
    wait_until(lambda: g.board.world.vacuum.level_kpa == 0.0, 3.0, "vacuum off")


def test_grip_with_feedback_then_release(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.8), fast_profile(tmp_path)) as g:
        client = g.gripper
        t0 = time.monotonic()
        handle = client.send(1.0)
        assert handle.accepted
        grip = client.outcome(handle)
        assert grip.status == "succeeded"
        assert grip.result.reached_goal and grip.result.stalled  # held: pressing, not moving
        g.wait_phase("hold", 3.0)
        assert g.board.world.contact.state == "sealed"
        assert grip.result.position == pytest.approx(1.0, abs=0.06)  # wrapped at 250 kPa
        model = EffortModel(Design(alpha_deg=4.5))
        # The effort is the model's force at the inflation the result reports (hold comes at
        # 95 % of the wrap; on a loaded machine the last reading may be a little below 250).
        assert grip.result.effort == pytest.approx(
            model.force_n(grip.result.position * 250.0), rel=0.02
        )
        assert grip.result.effort > model.force_n(0.9 * 250.0)
        # Feedback all through the attempt (attach 0.8 s + settle + wrap: over 1.5 s at
        # 20 Hz; its rate and latency are figures of bench/gripper_action.py).
        feedback = client.feedback_since(t0)
        assert len(feedback) >= 10
        first, last = feedback[0][1], feedback[-1][1]
        assert first.position < 0.1 and not first.reached_goal and not first.stalled
        assert last.position > 0.5  # the wrap showed up in the feedback as it happened

        t1 = time.monotonic()
        release = client.outcome(client.send(0.0))
        assert release.status == "succeeded"
        assert release.result.reached_goal and not release.result.stalled
        assert release.result.position < 0.05
        assert client.feedback_since(t1)  # feedback while releasing too
        assert_safe(g)
        vacuum_off(g)
        g.wait_phase("idle")


def test_max_effort_caps_the_wrap_through_the_model(tmp_path: Path) -> None:
    model = EffortModel(Design(alpha_deg=4.5))
    cap_n = 1.0
    capped_kpa = model.capped_wrap_kpa(cap_n, 250.0)
    assert 150.0 < capped_kpa < 240.0  # a cap that binds, well inside the arm's range
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        client = g.gripper
        grip = client.outcome(client.send(1.0, max_effort=cap_n))
        assert grip.status == "succeeded" and grip.result.reached_goal
        # reached = 95 % of the capped wrap: the rise goes on to the cap after the outcome
        wait_until(
            lambda: abs(g.board.world.inflation.pressure_kpa - capped_kpa) < 6.0,
            5.0,
            "settled at the capped wrap",
        )
        assert g.board.max_inflation_seen_kpa == pytest.approx(capped_kpa, abs=6.0)
        assert grip.result.effort <= cap_n * 1.05
        assert g.board.world.vacuum.level_kpa < -50.0  # the vacuum is never capped


@pytest.mark.parametrize("phase", ["attach", "wrap"])
def test_cancel_vents_and_ends_canceled(tmp_path: Path, phase: str) -> None:
    # A seal that takes 3 s keeps the goal in attach; a 3 s wrap keeps it in wrap.
    delay, wrap = (3.0, 0.4) if phase == "attach" else (0.5, 3.0)
    profile = fast_profile(tmp_path, wrap_s=wrap, wrap_timeout_s=wrap + 2.0)
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=delay), profile) as g:
        client = g.gripper
        handle = client.send(1.0)
        assert handle.accepted
        g.wait_phase(phase, 10.0)
        if phase == "wrap":
            wait_until(lambda: g.board.world.inflation.pressure_kpa > 30.0, 3.0, "inflating")
        else:
            wait_until(lambda: g.board.world.vacuum.level_kpa < -20.0, 3.0, "vacuum on")
        response = client.cancel(handle)
        assert len(response.goals_canceling) == 1
        outcome = client.outcome(handle)
        assert outcome.status == "canceled"
        assert not outcome.result.reached_goal and not outcome.result.stalled
        assert_safe(g)  # inflation vented, setpoint 0
        vacuum_off(g)  # as abort does: an attached object is let go
        g.wait_phase("idle")


def test_a_newer_goal_preempts_the_active_one(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=1.5), fast_profile(tmp_path)) as g:
        client = g.gripper
        first = client.send(1.0)
        g.wait_phase("attach")
        second = client.send(1.0)  # MoveIt sending "close" again: joins the running attempt
        assert second.accepted
        assert client.outcome(first).status == "aborted"  # preempted
        assert g.phase() == "attach"  # nothing vented or restarted
        assert client.outcome(second).status == "succeeded"
        g.wait_phase("hold", 3.0)
        # A grip goal while holding succeeds at once; a release takes over from it.
        again = client.outcome(client.send(1.0), timeout=2.0)
        assert again.status == "succeeded" and again.result.stalled
        assert client.outcome(client.send(0.0)).status == "succeeded"
        assert_safe(g)
        # A release goal preempts a grip in attach: the gripper lets go at once.
        grip = client.send(1.0)
        g.wait_phase("attach")
        release = client.send(0.0)
        assert client.outcome(grip).status == "aborted"
        assert client.outcome(release).status == "succeeded"
        assert_safe(g)
        vacuum_off(g)


def test_a_grip_goal_during_the_task_sequence_is_rejected(tmp_path: Path) -> None:
    profile = fast_profile(tmp_path, lift_s=10.0)  # the rejection lands inside the lift
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), profile) as g:
        client = g.gripper
        assert g.trigger("start_task").success
        g.wait_phase("lift", 10.0)
        assert not client.send(1.0).accepted
        g.wait_phase("transport", 20.0)  # the refusal changed nothing: the task went on
        with g.lock:
            phases = list(g.phases)
        assert phases[phases.index("lift") :][:3] == ["lift", "wrap", "transport"], phases


@pytest.mark.parametrize(
    ("position", "max_effort"),
    [(math.nan, 0.0), (math.inf, 0.0), (1.0, math.nan), (1.0, -math.inf), (1.0, -0.5)],
)
def test_bad_goals_are_rejected_and_nothing_moves(
    tmp_path: Path, position: float, max_effort: float
) -> None:
    with graph("empty", fast_profile(tmp_path)) as g:
        client = g.gripper
        assert not client.send(position, max_effort).accepted
        # Refused in the goal callback, before anything is submitted: no attempt, no command.
        assert g.task.core.machine.status().attempt_id == 0
        assert g.phase() == "idle"
        assert g.board.vacuum_setpoint_kpa == 0.0 and g.board.inflation_setpoint_kpa == 0.0


def test_no_contact_aborts_with_the_reason(tmp_path: Path) -> None:
    with graph("empty", fast_profile(tmp_path, attach_timeout_s=1.0)) as g:
        diagnostics = ActionDiagnostics(g)
        client = g.gripper
        outcome = client.outcome(client.send(1.0))
        assert outcome.status == "aborted" and not outcome.result.reached_goal
        wait_until(lambda: diagnostics.get("last_reason") == "attach_timeout", 3.0, "reason")
        assert "no contact" in diagnostics.get("last_text")
        assert_safe(g)
        vacuum_off(g)


def vacuum_seen_by_driver(g: Graph) -> float:
    sample = hardware_of(g.driver).last_sample(Line.VACUUM)
    return sample.kpa if sample is not None else 0.0


def test_link_cut_mid_goal_aborts_with_the_reason(tmp_path: Path) -> None:
    profile = fast_profile(tmp_path, attach_timeout_s=8.0)
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=5.0), profile) as g:
        diagnostics = ActionDiagnostics(g)
        client = g.gripper
        handle = client.send(1.0)
        g.wait_phase("attach")
        # Cut once the vacuum is building (its command answered), not during the call itself:
        # a call the cut interrupts fails as a driver fault, a different (also tested) reason.
        wait_until(lambda: vacuum_seen_by_driver(g) < -20.0, 5.0, "vacuum building")
        sim_boards(g.driver)[0].cut_link()
        outcome = client.outcome(handle, timeout=10.0)
        assert outcome.status == "aborted" and not outcome.result.reached_goal
        wait_until(lambda: diagnostics.get("last_reason") == "link_lost", 3.0, "reason")
        assert g.phase() == "fault"


def test_release_then_grip_at_once_attaches_afresh_and_holds(tmp_path: Path) -> None:
    """Issue 17 item 2: the grip used to join the release, do nothing and abort after 30 s."""
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        client = g.gripper
        assert client.outcome(client.send(1.0)).status == "succeeded"
        g.wait_phase("hold", 3.0)  # the phase topic, not the result, says so
        release = client.send(0.0)
        grip = client.send(1.0)  # as soon as the release is accepted
        assert release.accepted and grip.accepted
        assert client.outcome(release).status == "aborted"  # preempted by the grip
        # Well inside the 30 s grip_timeout_s: the fresh attempt's own phases end it.
        outcome = client.outcome(grip, timeout=10.0)
        assert outcome.status == "succeeded" and outcome.result.reached_goal
        assert g.task.core.machine.status().attempt_id == 2

        def held_again_after_a_fresh_attach() -> bool:
            with g.lock:
                phases = list(g.phases)
            return phases[-1:] == ["hold"] and "attach" in phases[phases.index("hold") + 1 :]

        wait_until(held_again_after_a_fresh_attach, 3.0, "hold after a fresh attach")
        assert g.board.world.contact.state == "sealed"


def test_a_storm_of_100_goals_from_two_clients_answers_and_ends_every_goal(tmp_path: Path) -> None:
    """100 goals in well under a second, grips and releases, from two clients: none may vanish
    unanswered (the default service history kept 10 and dropped the rest), each one taken ends."""
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.3), fast_profile(tmp_path)) as g:
        clients = [g.gripper.client, g.other_gripper.client]
        assert all(c.wait_for_server(timeout_sec=5.0) for c in clients)
        lock = threading.Lock()
        answers: list[bool] = []  # accepted?
        results: list[int] = []  # action_msgs GoalStatus of each taken goal
        settled = threading.Event()

        def check_settled() -> None:
            if len(answers) == 100 and len(results) == sum(answers):
                settled.set()

        def on_result(future) -> None:
            with lock:
                results.append(future.result().status)
                check_settled()

        def on_answer(future) -> None:
            handle = future.result()
            with lock:
                answers.append(handle.accepted)
                check_settled()
            if handle.accepted:
                handle.get_result_async().add_done_callback(on_result)  # at once: results expire

        for i in range(100):
            goal = GripperCommand.Goal()
            goal.command.position = 0.0 if i % 3 == 0 else 1.0
            clients[i % 2].send_goal_async(goal).add_done_callback(on_answer)
        assert settled.wait(60.0), f"{len(answers)} answered, {len(results)} ended"
        # Nothing runs a task: every goal is taken (a grip is refused only if the driver is
        # not ready, e.g. a board watchdog tripped on a starved machine).
        assert sum(answers) >= 50 and {STATUS[s] for s in results} <= {"succeeded", "aborted"}
        wait_until(lambda: g.phase() in ("hold", "idle", "fault"), 10.0, "the gripper at rest")
        assert g.task.gripper_action.goals.active_id is None
