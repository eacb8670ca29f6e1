"""A small plant standing in for the node + board, for the task machine's tests.

It executes the machine's actions (vacuum, inflation with a first-order response, arm calls
answered after a delay) and feeds readings, contact events and ticks back, all on an injected
clock (no sleeps).
"""

from __future__ import annotations

import math
from dataclasses import replace

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactEvent, ContactEventKind
from octogripper_ros.task.events import (
    ArmResult,
    CallArm,
    DriverFault,
    Phase,
    PhaseChanged,
    Pressures,
    SetInflation,
    SetVacuum,
    TaskRequest,
    Vent,
)
from octogripper_ros.task.machine import TaskMachine

DT = 0.01
ARM_CFG = TaskConfig(
    lift_service="arm/lift", transport_service="arm/transport", deliver_service="arm/place"
)


def contact(kind: ContactEventKind, t: float) -> ContactEvent:
    return ContactEvent(kind, t, t - 0.005, -60.0, -80.0, -20.0, 3, f"test {kind.value}")


class Plant:
    """Executes actions and produces the machine's inputs."""

    def __init__(
        self,
        config: TaskConfig | None = None,
        *,
        seal_at: float | None = 0.5,  # after vacuum-on
        arm_delay: float = 1.0,
        arm_ok: bool = True,
        arm_answers: bool = True,
        arm_motions: tuple[str, ...] = (
            "lift",
            "transport",
            "deliver",
        ),  # where arm_ok/answers apply
        vent_works: bool = True,
        inflation_tau: float = 0.1,
        inflation_max: float = 1000.0,  # a regulator that cannot reach the target
        t0: float = 0.0,
    ) -> None:
        self.m = TaskMachine(config, now=t0)
        self.cfg = self.m.config
        self.t = t0
        self.seal_at, self.arm_delay, self.arm_ok = seal_at, arm_delay, arm_ok
        self.arm_answers, self.inflation_tau, self.inflation_max = (
            arm_answers, inflation_tau, inflation_max,
        )  # fmt: skip
        self.arm_motions, self.vent_works = arm_motions, vent_works
        self.record: list[tuple[float, object]] = []
        self.vac_on = False
        self.vac_on_at: float | None = None
        self.sealed = False
        self.inflation = 0.0
        self.inflation_sp = 0.0
        self.arm_calls: list[tuple[float, CallArm]] = []

    # -- plumbing -----------------------------------------------------------------------
    def apply(self, actions) -> list:
        for a in actions:
            self.record.append((self.t, a))
            if isinstance(a, SetVacuum):
                if a.on and not self.vac_on:
                    self.vac_on_at, self.sealed = self.t, False
                self.vac_on = a.on
            elif isinstance(a, SetInflation) and (a.kpa > 0 or self.vent_works):
                self.inflation_sp = a.kpa
            elif isinstance(a, Vent) and self.vent_works:
                self.inflation_sp = 0.0
            elif isinstance(a, CallArm):
                self.arm_calls.append((self.t + self.arm_delay, a))
        return actions

    def request(self, req: TaskRequest):
        d = self.m.request(req, self.t)
        self.apply(d.actions)
        return d

    def event(self, ev) -> list:
        return self.apply(self.m.handle(ev, self.t))

    def step(self) -> None:
        self.t = round(self.t + DT, 9)
        target = min(self.inflation_sp, self.inflation_max)
        self.inflation += (target - self.inflation) * (1 - math.exp(-DT / self.inflation_tau))
        vac = 0.0 if self.vent_works else -60.0
        if self.vac_on:
            vac = -80.0 if self.sealed else -60.0
            assert self.vac_on_at is not None  # set when the vacuum went on
            seal_due = self.seal_at is not None and self.t - self.vac_on_at >= self.seal_at
            if seal_due and not self.sealed:
                self.sealed = True
                self.event(contact(ContactEventKind.SEALED, self.t))
        for due, call in list(self.arm_calls):
            if self.t >= due:
                self.arm_calls.remove((due, call))
                faulty = call.motion in self.arm_motions
                if self.arm_answers or not faulty:
                    ok = self.arm_ok or not faulty
                    self.event(ArmResult(call.call_id, ok, "arm says so"))
        self.event(Pressures(self.inflation, vac))
        self.apply(self.m.tick(self.t))

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / DT)):
            self.step()

    def run_until(self, phase: Phase, limit: float = 60.0) -> None:
        end = self.t + limit
        while self.m.phase is not phase:
            assert self.t < end, f"never reached {phase}; stuck in {self.m.phase}"
            self.step()

    # -- views --------------------------------------------------------------------------
    def of(self, kind) -> list:
        return [a for _, a in self.record if isinstance(a, kind)]

    def phase_times(self) -> list[tuple[Phase, float]]:
        return [(a.phase, t) for t, a in self.record if isinstance(a, PhaseChanged)]


def assert_made_safe(actions, vacuum_off: bool = True) -> None:
    assert SetInflation(0.0) in actions and Vent() in actions
    assert (SetVacuum(False) in actions) is vacuum_off


# ---- positioning helper for failure tests -------------------------------------------------
def drive_to(phase: Phase, config: TaskConfig | None = None, **plant) -> Plant:
    cfg = config or TaskConfig()
    if phase is Phase.DELIVER and not cfg.deliver_service:
        cfg = replace(cfg, deliver_s=1.0)  # a deliver phase that lasts
    if phase is Phase.RELEASE:
        cfg = replace(cfg, release_s=2.0)
        plant.setdefault("vent_works", False)  # never reads ambient: release lasts release_s
    p = Plant(cfg, **plant)
    p.request(TaskRequest.GRIP if phase is Phase.HOLD else TaskRequest.START_TASK)
    if phase is not Phase.ATTACH:
        p.run_until(phase)
    p.record.clear()
    return p


TASK_ACTIVE = [Phase.ATTACH, Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.RELEASE]


def fault_of(p: Plant, actions) -> PhaseChanged:
    changes = [a for a in actions if isinstance(a, PhaseChanged)]
    assert changes and changes[-1].phase is Phase.FAULT, changes
    assert p.m.phase is Phase.FAULT
    return changes[-1]


# ---- requests -------------------------------------------------------------------------------
ALL_PHASES = [*TASK_ACTIVE, Phase.HOLD, Phase.FAULT, Phase.IDLE]


def plant_in(phase: Phase) -> Plant:
    if phase is Phase.FAULT:
        p = drive_to(Phase.LIFT)
        p.event(DriverFault())
        return p
    return Plant() if phase is Phase.IDLE else drive_to(phase)
