"""DriverCalls: the task's vent and set_vacuum calls reach the driver in the machine's order,
so a driver's priority vent never voids the vacuum-on of a grip sent right after a release."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis_profiles import examples

from octogripper_ros.task.driver_calls import Call, CallKind, DriverCalls

VENT, VACUUM = CallKind.VENT, CallKind.VACUUM


def kinds(calls: list[Call]) -> list[tuple[CallKind, bool]]:
    return [(c.kind, c.on) for c in calls]


def test_release_then_grip_at_once_keeps_the_vacuum_on_behind_the_vent() -> None:
    d = DriverCalls()
    sent = d.vent(0.0) + d.vacuum(False, 0.0)  # release: vent, vacuum off (both go out)
    assert kinds(sent) == [(VENT, False), (VACUUM, False)]
    assert d.vacuum(True, 0.0) == []  # the grip's vacuum-on waits
    vent, off = sent
    calls, failure = d.answered(off.call_id, True, "", 0.01)
    assert calls == [] and failure == ""  # still behind the vent
    calls, failure = d.answered(vent.call_id, True, "", 0.02)
    assert kinds(calls) == [(VACUUM, True)] and failure == ""
    assert d.answered(calls[0].call_id, True, "", 0.03) == ([], "") and d.idle


def test_a_storm_becomes_the_last_wish_not_a_queue() -> None:
    d = DriverCalls()
    (first,) = d.vacuum(True, 0.0)
    for i in range(100):
        assert d.vacuum(i % 2 == 0, 0.0) == []  # one set_vacuum at a time
    calls, _ = d.answered(first.call_id, True, "", 0.01)
    assert kinds(calls) == [(VACUUM, False)]  # the 100th wish (i = 99: off), once
    assert d.stats["coalesced"] == 99


def test_a_vent_never_waits_and_a_vacuum_off_does_not_wait_for_it() -> None:
    d = DriverCalls()
    (on,) = d.vacuum(True, 0.0)
    assert kinds(d.vent(0.0)) == [(VENT, False)]  # while a set_vacuum is in flight
    assert kinds(d.vent(0.0)) == [(VENT, False)]
    assert d.vacuum(False, 0.0) == []  # behind the set_vacuum in flight, not the vents
    calls, _ = d.answered(on.call_id, True, "", 0.01)
    assert kinds(calls) == [(VACUUM, False)]


def test_only_a_failure_nothing_replaced_is_reported() -> None:
    d = DriverCalls()
    (on,) = d.vacuum(True, 0.0)
    d.vacuum(False, 0.0)  # an abort's vacuum-off is waiting
    calls, failure = d.answered(on.call_id, False, "VAC overtaken by VENT", 0.01)
    assert failure == "" and kinds(calls) == [(VACUUM, False)] and d.stats["moot_failures"] == 1
    calls, failure = d.answered(calls[0].call_id, False, "link is disconnected", 0.02)
    assert failure == "driver set_vacuum failed: link is disconnected"
    (vent,) = d.vent(0.03)
    assert d.answered(vent.call_id, False, "no link", 0.04)[1] == "driver vent failed: no link"


def test_a_call_that_never_answers_fails_after_the_timeout_and_the_next_goes() -> None:
    d = DriverCalls(answer_timeout_s=5.0)
    (on,) = d.vacuum(True, 0.0)
    d.vacuum(False, 1.0)
    assert d.tick(4.9) == ([], [])
    calls, failures = d.tick(5.0)
    assert kinds(calls) == [(VACUUM, False)] and failures == []  # replaced: moot
    assert d.answered(on.call_id, True, "late", 5.1) == ([], "")  # its late answer: ignored
    calls, failures = d.tick(10.0)
    assert failures == ["driver set_vacuum failed: no answer within 5 s"]


wishes = st.lists(
    st.one_of(
        st.tuples(st.just("vent")),
        st.tuples(st.just("vacuum"), st.booleans()),
        st.tuples(st.just("answer"), st.integers(0, 5), st.booleans()),
        st.tuples(st.just("wait"), st.sampled_from([0.1, 6.0])),
    ),
    max_size=60,
)


@settings(max_examples=examples(300), deadline=None)
@given(script=wishes)
def test_whatever_comes_the_order_holds_and_the_last_wish_wins(script) -> None:
    d = DriverCalls(answer_timeout_s=5.0)
    now = 0.0
    in_flight: dict[int, tuple[Call, float]] = {}  # what the driver has not answered yet
    last_wish: bool | None = None
    last_sent: bool | None = None

    def went(calls: list[Call]) -> None:
        nonlocal last_sent
        for call in calls:
            flying = [c for c, _ in in_flight.values()]
            if call.kind is VACUUM:
                assert not any(c.kind is VACUUM for c in flying)  # one at a time
                if call.on:  # never while a vent sent before it is unanswered
                    assert not any(c.kind is VENT for c in flying)
                last_sent = call.on
            in_flight[call.call_id] = (call, now)

    for step in script:
        if step[0] == "vent":
            went(d.vent(now))
        elif step[0] == "vacuum":
            last_wish = step[1]
            went(d.vacuum(step[1], now))
        elif step[0] == "answer" and in_flight:
            call_id = sorted(in_flight)[step[1] % len(in_flight)]
            del in_flight[call_id]
            went(d.answered(call_id, step[2], "x", now)[0])
        elif step[0] == "wait":
            now += step[1]
            for call_id, (_, sent) in list(in_flight.items()):
                if now - sent >= 5.0:
                    del in_flight[call_id]  # timed out: DriverCalls no longer waits for it
            went(d.tick(now)[0])
    # Every answer in: the last state sent is the last one asked for.
    while in_flight:
        call_id = min(in_flight)
        del in_flight[call_id]
        went(d.answered(call_id, True, "", now)[0])
    assert d.idle and last_sent == last_wish
