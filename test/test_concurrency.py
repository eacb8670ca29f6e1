"""Several clients calling grip/start_task/release/abort at once: one wins, the rest are told."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from rclpy.node import Node
from std_srvs.srv import Trigger
from task_graph import assert_safe, fast_profile, graph, scene_file

pytestmark = pytest.mark.ros


def fire_together(nodes: list[Node], names: list[str], timeout: float = 30.0) -> list:
    """Call one service per node, all released at the same moment; return the responses."""
    clients = [node.create_client(Trigger, name) for node, name in zip(nodes, names, strict=True)]
    for client in clients:
        assert client.wait_for_service(timeout_sec=5.0)
    barrier = threading.Barrier(len(clients))
    results: list = [None] * len(clients)

    def go(i: int) -> None:
        barrier.wait()
        results[i] = clients[i].call(Trigger.Request(), timeout_sec=timeout)

    threads = [threading.Thread(target=go, args=(i,)) for i in range(len(clients))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout + 5)
    return results


def test_simultaneous_grips_and_starts_exactly_one_wins(tmp_path: Path) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        users = [Node(f"user{i}", context=g.user.context) for i in range(6)]
        g.executor_add(users)
        names = ["grip", "start_task", "grip", "start_task", "grip", "start_task"]
        results = fire_together(users, names)
        assert all(r is not None for r in results)
        accepted = [(n, r) for n, r in zip(names, results, strict=True) if r.success]
        refused = [r for r in results if not r.success]
        assert len(accepted) == 1, [(n, r.message) for n, r in zip(names, results, strict=True)]
        assert all("busy" in r.message for r in refused)
        winner = accepted[0][0]
        g.wait_phase("hold" if winner == "grip" else "idle", 20.0)
        assert g.task.core.machine.status().attempt_id == 1  # one attempt only, ever


def test_release_and_abort_racing_during_transitions_leave_a_consistent_machine(
    tmp_path: Path,
) -> None:
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.5), fast_profile(tmp_path)) as g:
        users = [Node(f"racer{i}", context=g.user.context) for i in range(4)]
        g.executor_add(users)
        assert g.trigger("grip").success
        results = fire_together(users, ["release", "abort", "release", "abort"])
        releases, aborts = results[0::2], results[1::2]
        assert all(r.success for r in aborts)  # abort is accepted in every phase
        assert sum(r.success for r in releases) <= 1  # one release at most; the rest are told
        assert all("refused" in r.message for r in releases if not r.success)
        g.wait_phase("idle", 5.0)
        assert g.task.core.machine.phase == "idle"
        assert_safe(g)
        assert g.trigger("grip").success  # and it still works afterwards


def test_a_storm_of_100_calls_from_two_clients_answers_every_one(tmp_path: Path) -> None:
    """grip/release/abort/start_task, 100 in well under a second: none vanish unanswered (the
    default service history kept 10), each answer says what happened or why not."""
    with graph(scene_file(tmp_path, "sheet", contact_delay_s=0.3), fast_profile(tmp_path)) as g:
        users = [Node(f"storm{i}", context=g.user.context) for i in range(2)]
        g.executor_add(users)
        names = ["grip", "release", "abort", "start_task"]
        clients = [[user.create_client(Trigger, name) for name in names] for user in users]
        assert all(c.wait_for_service(timeout_sec=5.0) for row in clients for c in row)
        lock, answers = threading.Lock(), []
        all_answered = threading.Event()

        def on_answer(future) -> None:
            with lock:
                answers.append(future.result())
                if len(answers) == 100:
                    all_answered.set()

        for i in range(100):
            client = clients[i % 2][(i * 7 // 3) % 4]
            client.call_async(Trigger.Request()).add_done_callback(on_answer)
        assert all_answered.wait(60.0), f"{len(answers)} of 100 answered"
        # Each says what happened: done, refused and why, or how a grip attempt ended.
        endings = ("refused (", "aborted (", "failed (", "no outcome within")
        assert all(a.success or a.message.startswith(endings) for a in answers), answers
        assert g.trigger("abort").success
        g.wait_phase("idle", 5.0)
        assert_safe(g)
