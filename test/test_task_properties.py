"""Property test: arbitrary event/request/tick sequences never break the machine's promises."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactEvent, ContactEventKind
from octogripper_ros.task.events import (
    FAILURES,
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
from octogripper_ros.task.machine import TaskInput, TaskMachine

CONFIGS = [
    TaskConfig(),
    TaskConfig(lift_service="a/lift", transport_service="a/move", deliver_service="a/place",
               arm_timeout_s=5.0),
    TaskConfig(grip_wraps=False, seal_settle_s=0.0, lift_s=0.0, transport_s=0.0, release_s=0.0),
    TaskConfig(wrap_kpa=170.0, wrap_require_pressure=False, hold_vacuum_on=()),
]  # fmt: skip

readings = st.one_of(
    st.none(), st.floats(-120, 400), st.just(math.nan), st.sampled_from([0.0, 170.0, 250.0])
)
# Progress-making steps are listed several times so that runs get deep into the flows
# (lift, wrap, transport, hold ...) before a fault or abort ends them.
progress = st.one_of(
    st.tuples(st.just("request"), st.sampled_from([TaskRequest.GRIP, TaskRequest.START_TASK])),
    st.tuples(st.just("contact"), st.just(ContactEventKind.SEALED)),
    st.tuples(st.just("pressure"), readings, readings),
    st.tuples(st.just("arm"), st.just(True), st.just(True)),
    st.tuples(st.just("tick")),
)
steps = st.one_of(
    st.tuples(st.just("advance")),  # whatever the current phase waits for, then time passes
    st.tuples(st.just("advance")),
    progress,
    st.tuples(st.just("request"), st.sampled_from(list(TaskRequest))),
    st.tuples(st.just("contact"), st.sampled_from(list(ContactEventKind))),
    st.tuples(st.just("arm"), st.booleans(), st.booleans()),  # (answer the last call?, success)
    st.tuples(st.sampled_from(["fault", "link_lost", "link_restored"])),
)


class Checker:
    def __init__(self, m: TaskMachine) -> None:
        self.m = m
        self.inflation = 0.0
        self.vacuum = False
        self.last_call = 0
        self.finished: set[int] = set()

    def actions(self, actions) -> None:
        cfg = self.m.config
        for a in actions:
            if isinstance(a, SetInflation):
                assert 0.0 <= a.kpa <= cfg.wrap_kpa
                self.inflation = a.kpa
            elif isinstance(a, Vent):
                assert self.inflation == 0.0  # Vent always comes with (after) a zero setpoint
            elif isinstance(a, SetVacuum):
                self.vacuum = a.on
            elif isinstance(a, CallArm):
                self.last_call = a.call_id
            elif isinstance(a, Finished):
                assert a.attempt_id not in self.finished  # one answer per attempt
                self.finished.add(a.attempt_id)
            elif isinstance(a, PhaseChanged) and a.phase is Phase.FAULT:
                assert Vent() in actions and SetInflation(0.0) in actions
                assert a.reason in FAILURES and a.text
        st_ = self.m.status()
        assert isinstance(self.m.phase, Phase) and self.m.phase in set(Phase)
        assert st_.inflation_setpoint_kpa == self.inflation
        assert st_.vacuum_on == self.vacuum
        if self.m.phase in (Phase.IDLE, Phase.FAULT):
            assert self.inflation == 0.0


@settings(max_examples=300, deadline=None)
@given(
    cfg=st.sampled_from(CONFIGS),
    script=st.lists(
        st.tuples(steps, st.one_of(st.floats(0.0, 4.0), st.sampled_from([0.0, 0.5, 2.0, 6.0]))),
        max_size=80,
    ),
)
def test_random_sequences_keep_promises(cfg, script):
    m = TaskMachine(cfg, now=0.0)
    c = Checker(m)
    now = 0.0
    for step, dt in script:
        now += dt
        kind = step[0]
        if kind == "request":
            before = m.status()
            d = m.request(step[1], now)
            if not d.accepted:
                assert d.actions == [] and m.status() == before
            c.actions(d.actions)
            if step[1] is TaskRequest.ABORT:
                assert m.phase is Phase.IDLE and not c.vacuum and c.inflation == 0.0
            continue
        ev: TaskInput
        if kind == "advance":
            for ev in (
                ContactEvent(ContactEventKind.SEALED, now, now, -60.0, -80.0, -20.0, 3, "prop"),
                Pressures(m.config.wrap_kpa, 0.0),
                ArmResult(c.last_call, True, "prop"),
            ):
                c.actions(m.handle(ev, now))
            now += 6.1
            c.actions(m.tick(now))
            continue
        if kind == "contact":
            ev = ContactEvent(step[1], now, now, -60.0, -80.0, -20.0, 3, "prop")
        elif kind == "pressure":
            ev = Pressures(step[1], step[2])
        elif kind == "arm":
            ev = ArmResult(c.last_call if step[1] else c.last_call + 7, step[2], "prop")
        elif kind == "fault":
            ev = DriverFault("prop")
        elif kind == "link_lost":
            ev = LinkLost("prop")
        elif kind == "link_restored":
            ev = LinkRestored()
        else:
            c.actions(m.tick(now))
            continue
        c.actions(m.handle(ev, now))
    d = m.request(TaskRequest.ABORT, now)
    c.actions(d.actions)
    assert m.phase is Phase.IDLE and d.accepted
    c.actions(m.tick(now + 1000.0))
    assert m.phase is Phase.IDLE
